#include "product_writer.hpp"

#include "sylva/io/atomic_write.hpp"

namespace sylva::cli {
namespace fs = std::filesystem;

Product imageProduct(fs::path path, cv::Mat image) {
  return {std::move(path), [image = std::move(image)](const fs::path& p) { io::writeImageAtomic(p, image); }};
}

void writeAllOrNothing(const std::vector<Product>& products) {
  std::size_t done = 0;
  try {
    for (; done < products.size(); ++done) products[done].write(products[done].path);
  } catch (...) {
    for (std::size_t i = 0; i < done; ++i) {
      std::error_code ec;
      fs::remove(products[i].path, ec);
    }
    throw;
  }
}

void writeAllOrNothing(const std::vector<std::pair<fs::path, cv::Mat>>& images) {
  std::vector<Product> products;
  products.reserve(images.size());
  for (const auto& [path, image] : images) products.push_back(imageProduct(path, image));
  writeAllOrNothing(products);
}

}  // namespace sylva::cli
