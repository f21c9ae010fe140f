// The models family: user glTF models from a folder, normalised once and placed per item.
#include <algorithm>
#include <filesystem>

#include "core/error.h"
#include "dataset/families.h"
#include "render/scene.h"

namespace fs = std::filesystem;

namespace nlos::dataset {

// Loads every .gltf / .glb of f.folder (sorted by name, so the choice of model is reproducible):
// node transforms applied, centred on its bounding box and scaled to largest extent 1.
void load_models(FamilySpec& f) {
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(f.folder)) {
        std::string ext = e.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
        if (e.is_regular_file() && (ext == ".gltf" || ext == ".glb")) files.push_back(e.path().string());
    }
    std::sort(files.begin(), files.end());
    for (const std::string& file : files) {
        render::WallSpec wall;  // the wall quad is appended by the loader and skipped below
        render::Scene s = render::Scene::load_gltf(file, wall, true);
        ModelMesh m;
        m.file = file;
        Vec3 lo(1e300, 1e300, 1e300), hi(-1e300, -1e300, -1e300);
        const auto& tris = s.triangles();
        for (std::size_t i = 0; i < s.hidden_triangle_count(); ++i) {
            const render::Triangle& t = tris[i];
            for (const Vec3& p : {t.p0, t.p0 + t.e1, t.p0 + t.e2}) {
                m.positions.push_back(p);
                lo = Vec3(std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z));
                hi = Vec3(std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z));
            }
        }
        Vec3 ext = hi - lo;
        double e = std::max({ext.x, ext.y, ext.z});
        if (m.positions.empty() || !(e > 0))
            throw InputError(file, "the model has no extent (no triangles or all in one point)");
        Vec3 c = (lo + hi) * 0.5;
        for (Vec3& p : m.positions) p = (p - c) / e;
        f.models.push_back(std::move(m));
    }
}

void add_model(const FamilySpec& f, std::size_t model, double size, const Vec3& center, const scenes::Rotation& r,
               const scenes::Material& mat, const std::string& name, scenes::SceneModel& out) {
    const ModelMesh& mm = f.models.at(model);
    scenes::Mat3 R = r.matrix();
    scenes::Mesh mesh;
    mesh.name = name;
    mesh.material = mat;
    for (std::size_t i = 0; i + 2 < mm.positions.size(); i += 3) {
        Vec3 a = center + R * (mm.positions[i] * size);
        Vec3 b = center + R * (mm.positions[i + 1] * size);
        Vec3 c = center + R * (mm.positions[i + 2] * size);
        Vec3 n = cross(b - a, c - a);
        double len = length(n);
        if (!(len > 0)) continue;  // degenerate after scaling
        mesh.add_triangle(a, b, c, n / len);
    }
    if (mesh.indices.empty()) throw InputError(mm.file, "the model has only degenerate triangles");
    mesh.weld();
    out.meshes.push_back(std::move(mesh));
}

}  // namespace nlos::dataset
