// genmsg's md5 and full-definition rules (genmsg/gentools.py compute_md5_text / compute_full_text)
// re-implemented over .msg texts, so a bag we write names grid_map_msgs/GridMap exactly as a ROS
// installation with grid_map would.
#include "sylva_ros/message_definition.hpp"

#include <set>
#include <sstream>
#include <vector>

#include "sylva/core/error.hpp"
#include "sylva_ros/md5.hpp"

namespace sylva::ros1 {

namespace {

// Field texts written for this adapter from the message specifications (field order and types
// are the wire format; comments are ours).
const char* const kHeaderMsg =
    "# Standard metadata for higher-level stamped data types.\n"
    "uint32 seq\n"
    "time stamp\n"
    "string frame_id\n";
const char* const kPointMsg = "# A position in free space.\nfloat64 x\nfloat64 y\nfloat64 z\n";
const char* const kQuaternionMsg = "# An orientation as a quaternion.\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n";
const char* const kPoseMsg = "# A position and an orientation.\nPoint position\nQuaternion orientation\n";
const char* const kMultiArrayDimensionMsg =
    "string label   # name of the dimension\n"
    "uint32 size    # number of elements along it\n"
    "uint32 stride  # elements spanned by one step of the previous dimension\n";
const char* const kMultiArrayLayoutMsg =
    "# How a flat data array maps onto dimensions.\n"
    "MultiArrayDimension[] dim  # outermost first\n"
    "uint32 data_offset         # elements before the first one\n";
const char* const kFloat32MultiArrayMsg = "MultiArrayLayout layout  # layout of data\nfloat32[] data           # the elements\n";
const char* const kGridMapInfoMsg =
    "# Time and frame of the map.\n"
    "std_msgs/Header header\n"
    "# Cell side [m/cell].\n"
    "float64 resolution\n"
    "# Extent along x and y [m].\n"
    "float64 length_x\n"
    "float64 length_y\n"
    "# Pose of the map's centre in the header's frame [m].\n"
    "geometry_msgs/Pose pose\n";
const char* const kGridMapMsg =
    "# Geometry and header.\n"
    "GridMapInfo info\n"
    "# Names of the layers, in the order of data.\n"
    "string[] layers\n"
    "# Layers that must be valid for a cell to be valid (may be empty).\n"
    "string[] basic_layers\n"
    "# One array per layer.\n"
    "std_msgs/Float32MultiArray[] data\n"
    "# Start of the circular buffer along rows (outer) and columns (inner); 0 without wrap-around.\n"
    "uint16 outer_start_index\n"
    "uint16 inner_start_index\n";

bool isBuiltinType(const std::string& t) {
  static const std::set<std::string> builtins = {"bool",   "byte",   "char",   "int8",    "uint8",
                                                 "int16",  "uint16", "int32",  "uint32",  "int64",
                                                 "uint64", "float32", "float64", "string", "time",
                                                 "duration"};
  return builtins.count(t) > 0;
}

std::string trimmedField(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

struct MsgLine {
  std::string type;      // as written, e.g. "float32[]" or "Pose"
  std::string name;
  std::string constant;  // value text of a constant, empty for a field
  bool isConstant = false;
};

std::vector<MsgLine> parseMsg(const std::string& fullType, const std::string& text) {
  std::vector<MsgLine> out;
  std::istringstream in(text);
  std::string raw;
  int lineNo = 0;
  while (std::getline(in, raw)) {
    ++lineNo;
    std::string line = raw;
    const auto eq = line.find('=');
    const auto hash = line.find('#');
    // A string constant keeps its '#' characters (genmsg), other lines lose their comments.
    const bool stringConstant = eq != std::string::npos && (hash == std::string::npos || eq < hash) &&
                                trimmedField(line).rfind("string", 0) == 0;
    if (!stringConstant && hash != std::string::npos) line = line.substr(0, hash);
    line = trimmedField(line);
    if (line.empty()) continue;
    MsgLine m;
    const auto space = line.find_first_of(" \t");
    if (space == std::string::npos)
      throw Error(fullType, "line " + std::to_string(lineNo) + ": expected 'TYPE NAME', got '" + line + "'");
    m.type = line.substr(0, space);
    std::string rest = trimmedField(line.substr(space));
    if (const auto e = rest.find('='); e != std::string::npos) {
      m.isConstant = true;
      m.name = trimmedField(rest.substr(0, e));
      m.constant = trimmedField(rest.substr(e + 1));
    } else {
      m.name = rest;
    }
    if (m.name.empty() || m.name.find_first_of(" \t") != std::string::npos)
      throw Error(fullType, "line " + std::to_string(lineNo) + ": bad field name in '" + line + "'");
    out.push_back(std::move(m));
  }
  return out;
}

std::string bareType(const std::string& t) { return t.substr(0, t.find('[')); }

// "Header" -> std_msgs/Header, "Pose" in geometry_msgs -> geometry_msgs/Pose.
std::string resolvedType(const std::string& bare, const std::string& ownerType) {
  if (bare == "Header") return "std_msgs/Header";
  if (bare.find('/') != std::string::npos) return bare;
  return ownerType.substr(0, ownerType.find('/')) + "/" + bare;
}

const std::string& definitionOf(const std::string& type, const MessageDefinitions& defs) {
  const auto it = defs.find(type);
  if (it == defs.end()) throw Error(type, "no message definition for this type");
  return it->second;
}

std::string md5TextRecursive(const std::string& type, const MessageDefinitions& defs, std::vector<std::string>& stack) {
  for (const std::string& s : stack)
    if (s == type) throw Error(type, "message definitions depend on each other in a cycle");
  stack.push_back(type);
  const std::vector<MsgLine> lines = parseMsg(type, definitionOf(type, defs));
  std::string text;
  for (const MsgLine& l : lines)
    if (l.isConstant) text += l.type + " " + l.name + "=" + l.constant + "\n";
  for (const MsgLine& l : lines) {
    if (l.isConstant) continue;
    const std::string bare = bareType(l.type);
    if (isBuiltinType(bare)) {
      text += l.type + " " + l.name + "\n";
    } else {
      text += md5Hex(md5TextRecursive(resolvedType(bare, type), defs, stack)) + " " + l.name + "\n";
    }
  }
  stack.pop_back();
  if (!text.empty()) text.pop_back();
  return text;
}

void collectDependencies(const std::string& type, const MessageDefinitions& defs, std::vector<std::string>& order,
                         std::vector<std::string>& stack) {
  for (const std::string& s : stack)
    if (s == type) throw Error(type, "message definitions depend on each other in a cycle");
  stack.push_back(type);
  for (const MsgLine& l : parseMsg(type, definitionOf(type, defs))) {
    if (l.isConstant) continue;
    const std::string bare = bareType(l.type);
    if (isBuiltinType(bare)) continue;
    const std::string dep = resolvedType(bare, type);
    bool seen = false;
    for (const std::string& o : order) seen = seen || o == dep;
    if (seen) continue;
    order.push_back(dep);
    collectDependencies(dep, defs, order, stack);
  }
  stack.pop_back();
}

}  // namespace

const MessageDefinitions& knownDefinitions() {
  static const MessageDefinitions defs = {
      {"std_msgs/Header", kHeaderMsg},
      {"geometry_msgs/Point", kPointMsg},
      {"geometry_msgs/Quaternion", kQuaternionMsg},
      {"geometry_msgs/Pose", kPoseMsg},
      {"std_msgs/MultiArrayDimension", kMultiArrayDimensionMsg},
      {"std_msgs/MultiArrayLayout", kMultiArrayLayoutMsg},
      {"std_msgs/Float32MultiArray", kFloat32MultiArrayMsg},
      {"grid_map_msgs/GridMapInfo", kGridMapInfoMsg},
      {"grid_map_msgs/GridMap", kGridMapMsg},
  };
  return defs;
}

std::string genmsgMd5Text(const std::string& type, const MessageDefinitions& definitions) {
  std::vector<std::string> stack;
  return md5TextRecursive(type, definitions, stack);
}

std::string genmsgMd5(const std::string& type, const MessageDefinitions& definitions) {
  return md5Hex(genmsgMd5Text(type, definitions));
}

std::string fullDefinition(const std::string& type, const MessageDefinitions& definitions) {
  std::vector<std::string> order, stack;
  collectDependencies(type, definitions, order, stack);
  std::string text = definitionOf(type, definitions);
  if (!text.empty() && text.back() != '\n') text += '\n';
  for (const std::string& dep : order) {
    text += std::string(80, '=') + "\nMSG: " + dep + "\n" + definitionOf(dep, definitions);
    if (text.back() != '\n') text += '\n';
  }
  text.pop_back();  // genmsg drops the final newline
  return text;
}

}  // namespace sylva::ros1
