// MD5 (RFC 1321) of a byte string as 32 lower-case hex digits — the digest ROS 1 uses to name a
// message type's layout (genmsg's md5sum). Not for security: ROS only compares layouts with it.
#pragma once

#include <string>
#include <string_view>

namespace sylva::ros1 {

std::string md5Hex(std::string_view bytes);

}  // namespace sylva::ros1
