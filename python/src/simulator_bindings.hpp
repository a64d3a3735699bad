// sylva.synth_scene: one frame of the 3D simulator (sim/frames.hpp, `sylva synth scene`) as Python
// objects, so a script gets a camera image, its truth, a labelled lidar scan and the rig
// calibration without files.
#pragma once

#include <pybind11/pybind11.h>

namespace sylva::python {

void bindSimulator(pybind11::module_& m);

}  // namespace sylva::python
