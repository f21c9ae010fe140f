// nlos._scene: `nlos scene <kind>` (apps/cmd_scene.cpp): the parametric scenes as glTF.
#include "core/atomic_file.h"
#include "python/src/bindings.h"
#include "scenes/gltf_writer.h"
#include "scenes/scene_kinds.h"

namespace nlos::pyglue {

void bind_scene(py::module_& m) {
    m.def(
        "_scene",
        [](const std::string& kind, const std::map<std::string, std::string>& values, py::object output) -> py::object {
            std::string out = output.is_none() ? "" : output.cast<std::string>();
            return guarded({out}, [&]() -> py::object {
                if (!out.empty()) check_output_path(out);
                scenes::SceneModel s;
                std::string doc;
                {
                    py::gil_scoped_release release;
                    s = scenes::build_scene(kind, values);
                    if (out.empty())
                        doc = scenes::gltf_json(s);
                    else
                        scenes::write_gltf(s, out);
                }
                if (out.empty()) return py::bytes(doc);
                return py::str(out);
            });
        },
        py::arg("kind"), py::arg("values"), py::arg("output"), "Internal: nlos.scene() (see there).");
    m.def(
        "scene_kinds",
        [] {
            py::dict d;
            for (auto& k : scenes::scene_kinds()) {
                py::dict params;
                for (auto& p : k.params)
                    params[py::str(p.name)] = py::dict(py::arg("default") = p.default_value, py::arg("help") = p.help);
                d[py::str(k.name)] = py::dict(py::arg("description") = k.description, py::arg("params") = params);
            }
            return d;
        },
        "The kinds of nlos.scene() (`nlos scene --help`): name -> {description, params: name -> {default, help}}.");
}

}  // namespace nlos::pyglue
