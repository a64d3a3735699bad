// Internal: the frame-dataset kinds behind openFrameDataset() / loadFrame() (not installed). Each
// kind lists its items from file names (open) and reads the parts a caller wants (load).
// frame_dataset.cpp holds the table; adding a kind is one row there plus its two functions.
#pragma once

#include <filesystem>
#include <string>

#include "sylva/core/frame.hpp"
#include "sylva/io/frame_dataset.hpp"

namespace sylva::io::detail {

// `rest` is the spec after "KIND:" (a folder, or a manifest file for csv). The returned dataset
// has kind, root and items (unsorted is fine: the caller sorts and checks ids).
using OpenKind = FrameDataset (*)(const std::string& rest);
using LoadKind = void (*)(const FrameDataset& dataset, const FrameItem& item, SensorSet wanted, Frame& frame);

FrameDataset openSimFrames(const std::string& rest);
void loadSimFrame(const FrameDataset&, const FrameItem&, SensorSet, Frame&);

FrameDataset openKittiFrames(const std::string& rest);
void loadKittiFrame(const FrameDataset&, const FrameItem&, SensorSet, Frame&);
FrameDataset openSemanticKittiFrames(const std::string& rest);
void loadSemanticKittiFrame(const FrameDataset&, const FrameItem&, SensorSet, Frame&);
FrameDataset openRellisFrames(const std::string& rest);
void loadRellisFrame(const FrameDataset&, const FrameItem&, SensorSet, Frame&);

FrameDataset openCamvidFrames(const std::string& rest);
void loadCamvidFrame(const FrameDataset&, const FrameItem&, SensorSet, Frame&);

// Today's io::Dataset (cwfid / csv / synthetic) and the oakland cloud dataset, as frame datasets.
FrameDataset openImageFrames(const std::string& kind, const std::string& rest);
void loadImageFrame(const FrameDataset&, const FrameItem&, SensorSet, Frame&);
FrameDataset openOaklandFrames(const std::string& rest);
void loadOaklandFrame(const FrameDataset&, const FrameItem&, SensorSet, Frame&);

// Shared by the kinds: a scan with (when `truth`) its .label split into semantic ids
// (cloud.labels) and instance ids; throws naming the label file when its count is wrong.
LidarSweep readSweep(const FrameItem& item, const std::string& role, bool truth);
// The sensors of an item from its roles: Camera when every `cameraRoles` entry exists, etc.
bool hasRole(const FrameItem& item, const std::string& role);
bool hasRolePrefix(const FrameItem& item, const std::string& prefix);

}  // namespace sylva::io::detail
