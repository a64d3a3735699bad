#include "sylva_ros/message_conversions.hpp"

#include <opencv2/imgproc.hpp>

#include <cstring>
#include <limits>
#include <string>

#include "sylva/core/error.hpp"

namespace sylva::ros1 {

namespace {

const char* const kImageSubject = "sensor_msgs/Image";
const char* const kCloudSubject = "sensor_msgs/PointCloud2";

struct ImageEncoding {
  int cvType = -1;
  bool swapRedBlue = false;  // the message's channel order is R, G, B (OpenCV's is B, G, R)
};

ImageEncoding encodingOf(const std::string& e) {
  if (e == "rgb8") return {CV_8UC3, true};
  if (e == "bgr8") return {CV_8UC3, false};
  if (e == "rgba8") return {CV_8UC4, true};
  if (e == "bgra8") return {CV_8UC4, false};
  if (e == "rgb16") return {CV_16UC3, true};
  if (e == "bgr16") return {CV_16UC3, false};
  if (e == "mono8" || e == "8UC1") return {CV_8UC1, false};
  if (e == "mono16" || e == "16UC1") return {CV_16UC1, false};
  if (e == "8UC4") return {CV_8UC4, false};
  if (e == "16UC4") return {CV_16UC4, false};
  throw Error(kImageSubject, "encoding '" + e +
                                 "' is not supported (rgb8, bgr8, rgba8, bgra8, rgb16, bgr16, 8UC4 / 16UC4 = R,G,B,NIR; "
                                 "mono8, mono16, 8UC1, 16UC1 for NIR)");
}

// The message's pixels as a Mat in the message's own channel order (a copy: the message may go).
cv::Mat rawMat(const msg::Image& m) {
  const ImageEncoding enc = encodingOf(toStd(m.encoding));
  if (m.width == 0 || m.height == 0) throw Error(kImageSubject, "empty image (" + std::to_string(m.width) + " x " + std::to_string(m.height) + ")");
  if (m.width > 1u << 15 || m.height > 1u << 15) throw Error(kImageSubject, "image larger than 32768 pixels on a side");
  const std::size_t rowBytes = static_cast<std::size_t>(m.width) * CV_ELEM_SIZE(enc.cvType);
  if (m.step < rowBytes)
    throw Error(kImageSubject, "step " + std::to_string(m.step) + " is less than width x pixel size = " + std::to_string(rowBytes));
  if (m.data.size() < static_cast<std::size_t>(m.step) * m.height)
    throw Error(kImageSubject, std::to_string(m.data.size()) + " data bytes, expected step x height = " +
                                   std::to_string(static_cast<std::size_t>(m.step) * m.height));
  cv::Mat mat(static_cast<int>(m.height), static_cast<int>(m.width), enc.cvType);
  for (int r = 0; r < mat.rows; ++r) std::memcpy(mat.ptr(r), m.data.data() + static_cast<std::size_t>(r) * m.step, rowBytes);
  if (m.is_bigendian && mat.depth() == CV_16U) {
    for (int r = 0; r < mat.rows; ++r) {
      auto* p = mat.ptr<std::uint16_t>(r);
      for (int k = 0; k < mat.cols * mat.channels(); ++k) p[k] = static_cast<std::uint16_t>((p[k] >> 8) | (p[k] << 8));
    }
  }
  return mat;
}

struct CloudField {
  int offset = -1;
  std::uint8_t datatype = 0;
};

std::size_t fieldSize(std::uint8_t t) {
  switch (t) {
    case msg::PointField::INT8:
    case msg::PointField::UINT8: return 1;
    case msg::PointField::INT16:
    case msg::PointField::UINT16: return 2;
    case msg::PointField::INT32:
    case msg::PointField::UINT32:
    case msg::PointField::FLOAT32: return 4;
    case msg::PointField::FLOAT64: return 8;
    default: return 0;
  }
}

float readCloudValue(const std::uint8_t* p, std::uint8_t t) {
  switch (t) {
    case msg::PointField::INT8: return static_cast<float>(*reinterpret_cast<const std::int8_t*>(p));
    case msg::PointField::UINT8: return static_cast<float>(*p);
    case msg::PointField::INT16: { std::int16_t v; std::memcpy(&v, p, 2); return static_cast<float>(v); }
    case msg::PointField::UINT16: { std::uint16_t v; std::memcpy(&v, p, 2); return static_cast<float>(v); }
    case msg::PointField::INT32: { std::int32_t v; std::memcpy(&v, p, 4); return static_cast<float>(v); }
    case msg::PointField::UINT32: { std::uint32_t v; std::memcpy(&v, p, 4); return static_cast<float>(v); }
    case msg::PointField::FLOAT32: { float v; std::memcpy(&v, p, 4); return v; }
    default: { double v; std::memcpy(&v, p, 8); return static_cast<float>(v); }
  }
}

CloudField findCloudField(const msg::PointCloud2& m, const std::string& name) {
  for (const auto& f : m.fields)
    if (toStd(f.name) == name) {
      if (fieldSize(f.datatype) == 0) throw Error(kCloudSubject, "field '" + name + "' has unknown datatype " + std::to_string(f.datatype));
      if (f.offset + fieldSize(f.datatype) > m.point_step)
        throw Error(kCloudSubject, "field '" + name + "' at offset " + std::to_string(f.offset) + " lies outside point_step " +
                                       std::to_string(m.point_step));
      return {static_cast<int>(f.offset), f.datatype};
    }
  return {};
}

void checkCloudSizes(const msg::PointCloud2& m) {
  if (m.is_bigendian) throw Error(kCloudSubject, "big-endian point data is not supported");
  if (static_cast<std::uint64_t>(m.width) * m.point_step > m.row_step)
    throw Error(kCloudSubject, "row_step " + std::to_string(m.row_step) + " is less than width x point_step");
  if (static_cast<std::uint64_t>(m.row_step) * m.height > m.data.size())
    throw Error(kCloudSubject, std::to_string(m.data.size()) + " data bytes, expected row_step x height = " +
                                   std::to_string(static_cast<std::uint64_t>(m.row_step) * m.height));
}

}  // namespace

cv::Mat matFromImageMessage(const msg::Image& message) {
  cv::Mat mat = rawMat(message);
  if (encodingOf(toStd(message.encoding)).swapRedBlue) {
    if (mat.channels() == 3) cv::cvtColor(mat, mat, cv::COLOR_RGB2BGR);
    else cv::cvtColor(mat, mat, cv::COLOR_RGBA2BGRA);
  }
  return mat;
}

MultispectralImage imageFromMessages(const msg::Image& colour, const msg::Image* nir) {
  const ImageEncoding enc = encodingOf(toStd(colour.encoding));
  const cv::Mat mat = rawMat(colour);
  const double sourceMax = mat.depth() == CV_8U ? 255.0 : 65535.0;
  MultispectralImage image(mat.size(), sourceMax);
  std::vector<cv::Mat> planes;
  cv::split(mat, planes);
  const bool fourBand = colour.encoding == "8UC4" || colour.encoding == "16UC4";
  if (mat.channels() == 1) {
    image.setBand(Band::Nir, planes[0]);
  } else {
    const int red = enc.swapRedBlue || fourBand ? 0 : 2, blue = enc.swapRedBlue || fourBand ? 2 : 0;
    image.setBand(Band::Red, planes[static_cast<std::size_t>(red)]);
    image.setBand(Band::Green, planes[1]);
    image.setBand(Band::Blue, planes[static_cast<std::size_t>(blue)]);
    if (fourBand) image.setBand(Band::Nir, planes[3]);
  }
  if (nir != nullptr) {
    const cv::Mat n = rawMat(*nir);
    if (n.channels() != 1) throw Error(kImageSubject, "NIR image encoding '" + toStd(nir->encoding) + "' has " + std::to_string(n.channels()) + " channels, expected 1");
    if (n.size() != mat.size())
      throw Error(kImageSubject, "NIR image is " + std::to_string(n.cols) + " x " + std::to_string(n.rows) + ", the colour image " +
                                     std::to_string(mat.cols) + " x " + std::to_string(mat.rows));
    if (n.depth() != mat.depth()) throw Error(kImageSubject, "NIR image bit depth differs from the colour image's");
    if (image.has(Band::Nir)) throw Error(kImageSubject, "a NIR image was given for a colour image that already has a NIR band");
    image.setBand(Band::Nir, n);
  }
  return image;
}

msg::Image imageMessage(const cv::Mat& mat, const std::string& encoding, const msg::Header& header) {
  msg::Image m;
  m.header = header;
  m.height = static_cast<std::uint32_t>(mat.rows);
  m.width = static_cast<std::uint32_t>(mat.cols);
  m.encoding = toRos(encoding);
  m.is_bigendian = 0;
  m.step = static_cast<std::uint32_t>(mat.cols * mat.elemSize());
  m.data.resize(static_cast<std::size_t>(m.step) * m.height);
  for (int r = 0; r < mat.rows; ++r) std::memcpy(m.data.data() + static_cast<std::size_t>(r) * m.step, mat.ptr(r), m.step);
  return m;
}

msg::Image maskMessage(const cv::Mat& mask, const msg::Header& header) {
  if (mask.type() != CV_8UC1) throw Error(kImageSubject, "a mask must be CV_8UC1");
  return imageMessage(mask, "mono8", header);
}

msg::Image scoreMessage(const cv::Mat& score, const msg::Header& header) {
  if (score.type() != CV_32FC1) throw Error(kImageSubject, "a score map must be CV_32FC1");
  return imageMessage(score, "32FC1", header);
}

PointCloud cloudFromMessage(const msg::PointCloud2& m) {
  checkCloudSizes(m);
  const CloudField fx = findCloudField(m, "x"), fy = findCloudField(m, "y"), fz = findCloudField(m, "z");
  if (fx.offset < 0 || fy.offset < 0 || fz.offset < 0) {
    std::string have;
    for (const auto& f : m.fields) have += (have.empty() ? "" : ", ") + toStd(f.name);
    throw Error(kCloudSubject, "no x, y, z fields (fields: " + (have.empty() ? std::string("none") : have) + ")");
  }
  for (const CloudField* f : {&fx, &fy, &fz})
    if (f->datatype != msg::PointField::FLOAT32 && f->datatype != msg::PointField::FLOAT64)
      throw Error(kCloudSubject, "x, y, z must be FLOAT32 or FLOAT64");
  const CloudField fi = findCloudField(m, "intensity");
  PointCloud cloud;
  const std::size_t n = static_cast<std::size_t>(m.width) * m.height;
  cloud.reserve(n);
  if (fi.offset >= 0) cloud.intensity.reserve(n);
  for (std::uint32_t r = 0; r < m.height; ++r)
    for (std::uint32_t c = 0; c < m.width; ++c) {
      const std::uint8_t* p = m.data.data() + static_cast<std::size_t>(r) * m.row_step + static_cast<std::size_t>(c) * m.point_step;
      cloud.x.push_back(readCloudValue(p + fx.offset, fx.datatype));
      cloud.y.push_back(readCloudValue(p + fy.offset, fy.datatype));
      cloud.z.push_back(readCloudValue(p + fz.offset, fz.datatype));
      if (fi.offset >= 0) cloud.intensity.push_back(readCloudValue(p + fi.offset, fi.datatype));
    }
  return cloud;
}

msg::PointCloud2 labelledCloudMessage(const msg::PointCloud2& in, const std::vector<std::uint32_t>& labels) {
  checkCloudSizes(in);
  const std::size_t n = static_cast<std::size_t>(in.width) * in.height;
  if (labels.size() != n)
    throw Error(kCloudSubject, std::to_string(labels.size()) + " labels for " + std::to_string(n) + " points");
  msg::PointCloud2 out;
  out.header = in.header;
  out.height = in.height;
  out.width = in.width;
  out.is_bigendian = 0;
  out.is_dense = in.is_dense;
  out.fields = in.fields;
  CloudField existing = findCloudField(in, "label");
  std::uint32_t labelOffset;
  if (existing.offset >= 0 && existing.datatype == msg::PointField::UINT32) {
    out.point_step = in.point_step;
    labelOffset = static_cast<std::uint32_t>(existing.offset);
  } else {
    if (existing.offset >= 0)
      throw Error(kCloudSubject, "the cloud already has a 'label' field that is not UINT32");
    labelOffset = (in.point_step + 3u) / 4u * 4u;
    out.point_step = labelOffset + 4u;
    msg::PointField f;
    f.name = "label";
    f.offset = labelOffset;
    f.datatype = msg::PointField::UINT32;
    f.count = 1;
    out.fields.push_back(f);
  }
  out.row_step = out.point_step * out.width;
  out.data.assign(static_cast<std::size_t>(out.row_step) * out.height, 0);
  std::size_t k = 0;
  for (std::uint32_t r = 0; r < in.height; ++r)
    for (std::uint32_t c = 0; c < in.width; ++c, ++k) {
      const std::uint8_t* src = in.data.data() + static_cast<std::size_t>(r) * in.row_step + static_cast<std::size_t>(c) * in.point_step;
      std::uint8_t* dst = out.data.data() + static_cast<std::size_t>(r) * out.row_step + static_cast<std::size_t>(c) * out.point_step;
      std::memcpy(dst, src, in.point_step);
      std::memcpy(dst + labelOffset, &labels[k], 4);
    }
  return out;
}

msg::PointCloud2 cloudMessage(const PointCloud& cloud, const msg::Header& header) {
  msg::PointCloud2 m;
  m.header = header;
  if (cloud.grid.organised() && static_cast<std::size_t>(cloud.grid.rows) * cloud.grid.cols == cloud.size()) {
    m.height = static_cast<std::uint32_t>(cloud.grid.rows);
    m.width = static_cast<std::uint32_t>(cloud.grid.cols);
  } else {
    m.height = 1;
    m.width = static_cast<std::uint32_t>(cloud.size());
  }
  const char* names[] = {"x", "y", "z", "intensity"};
  for (std::uint32_t k = 0; k < 4; ++k) {
    msg::PointField f;
    f.name = names[k];
    f.offset = 4 * k;
    f.datatype = msg::PointField::FLOAT32;
    f.count = 1;
    m.fields.push_back(f);
  }
  m.point_step = 16;
  m.row_step = m.point_step * m.width;
  m.is_bigendian = 0;
  m.is_dense = 0;
  m.data.resize(static_cast<std::size_t>(m.row_step) * m.height);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float v[4] = {cloud.x[i], cloud.y[i], cloud.z[i], cloud.hasIntensity() ? cloud.intensity[i] : 0.0f};
    std::memcpy(m.data.data() + 16 * i, v, 16);
  }
  return m;
}

}  // namespace sylva::ros1
