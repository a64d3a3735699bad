// ROS 1 message definitions (.msg text) and the two things ROS derives from them, computed as
// genmsg computes them — for message types that Debian does not package (grid_map_msgs).
//
// Contract
// - A definition is the text of a .msg file: one field per line, "TYPE NAME" (TYPE a builtin —
//   bool, byte, char, int8..uint64, float32, float64, string, time, duration — or a message type
//   "pkg/Type", "Type" (same package) or "Header" (= std_msgs/Header), each optionally with "[]" or
//   "[N]"), or a constant "TYPE NAME=VALUE"; '#' starts a comment; blank lines are ignored.
// - genmsgMd5(type): md5 of genmsg's "md5 text": the constants ("TYPE NAME=VALUE"), then the fields,
//   one per line, builtin fields as written ("float32[] data"), message fields as
//   "<md5 of the field's type> NAME" (array brackets dropped), lines joined by '\n', no trailing
//   newline. Identical to `rosmsg md5` for the same definitions.
// - fullDefinition(type): the "message_definition" a bag connection and a topic carry: the
//   type's text, then for each type it depends on (depth first, each once) a line of 80 '=', a line
//   "MSG: pkg/Type" and that type's text.
// - The lookup maps "pkg/Type" to its definition text. knownDefinitions() holds grid_map_msgs/GridMap
//   and GridMapInfo (as grid_map_msgs 1.x defines them; unchanged since 2015) and the std_msgs /
//   geometry_msgs types they use.
// - Errors: sylva::Error("<pkg/Type>", ...) for a type missing from the lookup, a malformed line or
//   a dependency cycle.
#pragma once

#include <map>
#include <string>

namespace sylva::ros1 {

using MessageDefinitions = std::map<std::string, std::string>;  // "pkg/Type" -> .msg text

const MessageDefinitions& knownDefinitions();

std::string genmsgMd5(const std::string& type, const MessageDefinitions& definitions = knownDefinitions());
std::string genmsgMd5Text(const std::string& type, const MessageDefinitions& definitions = knownDefinitions());
std::string fullDefinition(const std::string& type, const MessageDefinitions& definitions = knownDefinitions());

}  // namespace sylva::ros1
