// The parts of the extension module nlos._nlos, one per binding file.
#pragma once
#include "python/src/util.h"

namespace nlos::pyglue {

void bind_objects(py::module_& m);  // Capture, Volume, read_capture, read_volume
void bind_arrays(py::module_& m);   // Capture.from_arrays, load_arrays (after bind_objects)
void bind_render(py::module_& m);   // _render
void bind_recon(py::module_& m);    // _recon, methods, recon_parameters
void bind_scene(py::module_& m);    // _scene, scene_kinds
void bind_analyze(py::module_& m);  // _analyze

py::object read_capture_impl(const std::string& path, const MatReadOptions& mat);

}  // namespace nlos::pyglue
