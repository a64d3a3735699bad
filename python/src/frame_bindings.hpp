// Frames as Python dicts: sylva.FrameDataset (io/frame_dataset.hpp: sim:, rellis:, kitti:,
// semantickitti:, camvid: and the image kinds) and the conversion sylva.synth_scene shares.
//
// A frame becomes {'id', 'image' (MultispectralImage of the first camera), 'vegetation', 'classes',
// 'depth' (its pixel truth when present), 'points' ((N, 4) float32 of the first scan), 'point_classes'
// (uint32 semantic id per point when labelled), 'camera_matrix' (3x3) and 'lidar_to_camera' (4x4)
// when the frame has a camera + lidar calibration}; keys of parts the frame lacks are absent.
#pragma once

#include <pybind11/pybind11.h>

#include <memory>

#include "sylva/core/frame.hpp"
#include "sylva/core/ontology.hpp"

namespace sylva::python {

pybind11::dict frameToDict(const Frame& frame);
// Class names by id (index = id, "" where no class has it), for the dicts' *class_names keys.
std::vector<std::string> classNamesById(const Ontology& ontology);

void bindFrames(pybind11::module_& m);

}  // namespace sylva::python
