// sylva.FusionClassifier: the camera + lidar vegetation classifier of ch. 4
// (vegetation/fusion_classifier.hpp) on numpy arrays — an image, a scan and the rig calibration as
// matrices — so a script needs no dataset folder.
#pragma once

#include <pybind11/pybind11.h>

namespace sylva::python {

void bindFusion(pybind11::module_& m);

}  // namespace sylva::python
