#include "sylva_ros/bag_file.hpp"

#include <system_error>

#include "sylva/core/error.hpp"

namespace sylva::ros1 {

void writeBagAtomically(const std::filesystem::path& path, const std::function<void(rosbag::Bag&)>& fill,
                        rosbag::compression::CompressionType compression) {
  const std::filesystem::path partial = path.string() + ".partial";
  const auto discard = [&partial]() {
    std::error_code ec;
    std::filesystem::remove(partial, ec);
  };
  try {
    rosbag::Bag bag;
    bag.open(partial.string(), rosbag::bagmode::Write);
    bag.setCompression(compression);
    fill(bag);
    bag.close();
    std::filesystem::rename(partial, path);
  } catch (const rosbag::BagException& e) {
    discard();
    throw Error(path.string(), e.what());
  } catch (const std::filesystem::filesystem_error& e) {
    discard();
    throw Error(path.string(), e.code().message());
  } catch (...) {
    discard();
    throw;
  }
}

}  // namespace sylva::ros1
