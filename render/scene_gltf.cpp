// glTF 2.0 loading (tinygltf): every mesh primitive of the default scene, node transforms
// (matrix or TRS, through the hierarchy), pbrMetallicRoughness materials.
#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "render/scene.h"

namespace nlos::render {

namespace {

using Mat4 = std::array<double, 16>;  // column-major, as glTF stores it

Mat4 identity() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }

Mat4 mul(const Mat4& a, const Mat4& b) {
    Mat4 r{};
    for (int c = 0; c < 4; ++c)
        for (int rr = 0; rr < 4; ++rr) {
            double s = 0;
            for (int k = 0; k < 4; ++k) s += a[k * 4 + rr] * b[c * 4 + k];
            r[c * 4 + rr] = s;
        }
    return r;
}

Vec3 transform_point(const Mat4& m, const Vec3& p) {
    return {m[0] * p.x + m[4] * p.y + m[8] * p.z + m[12], m[1] * p.x + m[5] * p.y + m[9] * p.z + m[13],
            m[2] * p.x + m[6] * p.y + m[10] * p.z + m[14]};
}

// The normal matrix's action (the inverse transpose of m's 3 x 3 part) on n, unnormalised: the
// cofactors of m's columns c0, c1, c2 divided by its determinant; zero for a singular m (whose
// triangles are degenerate and dropped anyway).
Vec3 transform_normal(const Mat4& m, const Vec3& n) {
    Vec3 c0(m[0], m[1], m[2]), c1(m[4], m[5], m[6]), c2(m[8], m[9], m[10]);
    double det = dot(c0, cross(c1, c2));
    if (det == 0) return Vec3();
    return (cross(c1, c2) * n.x + cross(c2, c0) * n.y + cross(c0, c1) * n.z) / det;
}

Mat4 local_matrix(const tinygltf::Node& n) {
    if (n.matrix.size() == 16) {
        Mat4 m;
        for (int i = 0; i < 16; ++i) m[i] = n.matrix[i];
        return m;
    }
    Mat4 t = identity(), r = identity(), s = identity();
    if (n.translation.size() == 3) {
        t[12] = n.translation[0];
        t[13] = n.translation[1];
        t[14] = n.translation[2];
    }
    if (n.rotation.size() == 4) {
        double x = n.rotation[0], y = n.rotation[1], z = n.rotation[2], w = n.rotation[3];
        double l = std::sqrt(x * x + y * y + z * z + w * w);
        if (l > 0) {
            x /= l;
            y /= l;
            z /= l;
            w /= l;
        }
        r = {1 - 2 * (y * y + z * z),
             2 * (x * y + z * w),
             2 * (x * z - y * w),
             0,
             2 * (x * y - z * w),
             1 - 2 * (x * x + z * z),
             2 * (y * z + x * w),
             0,
             2 * (x * z + y * w),
             2 * (y * z - x * w),
             1 - 2 * (x * x + y * y),
             0,
             0,
             0,
             0,
             1};
    }
    if (n.scale.size() == 3) {
        s[0] = n.scale[0];
        s[5] = n.scale[1];
        s[10] = n.scale[2];
    }
    return mul(t, mul(r, s));
}

bool ignore_images(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int,
                   void*) {
    return true;  // textures are not used: only the material factors are
}

struct Loader {
    const tinygltf::Model& model;
    const std::string& path;
    std::vector<Triangle> hidden, wall;
    std::vector<std::array<Vec3, 3>> wall_normals;  // per wall triangle; zero without NORMAL
    bool wall_has_normals = false;
    std::vector<Box> boxes;
    bool frame_given = false;  // a relay_wall node's extras.relay_wall_frame
    WallSpec frame;

    [[noreturn]] void fail(const std::string& field, const std::string& what) const {
        throw InputError(path + (field.empty() ? "" : ": " + field), what);
    }

    // Byte pointer and stride of accessor `idx`, bounds-checked against its buffer.
    const unsigned char* access(int idx, int want_type, std::size_t& count, std::size_t& stride, int& comp) const {
        std::string field = "accessors[" + std::to_string(idx) + "]";
        if (idx < 0 || idx >= static_cast<int>(model.accessors.size())) fail(field, "does not exist");
        const auto& a = model.accessors[idx];
        if (a.sparse.isSparse) fail(field, "sparse accessors are not supported");
        if (want_type && a.type != want_type) fail(field, "has the wrong element type");
        if (a.bufferView < 0 || a.bufferView >= static_cast<int>(model.bufferViews.size()))
            fail(field + ".bufferView", "does not exist");
        const auto& bv = model.bufferViews[a.bufferView];
        if (bv.buffer < 0 || bv.buffer >= static_cast<int>(model.buffers.size()))
            fail("bufferViews[" + std::to_string(a.bufferView) + "].buffer", "does not exist");
        const auto& buf = model.buffers[bv.buffer];
        comp = a.componentType;
        std::size_t csize = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(comp));
        std::size_t ncomp = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
        if (csize == static_cast<std::size_t>(-1) || ncomp == static_cast<std::size_t>(-1))
            fail(field, "bad component type");
        std::size_t elem = csize * ncomp;
        stride = bv.byteStride ? bv.byteStride : elem;
        count = a.count;
        std::size_t begin = bv.byteOffset + a.byteOffset;
        if (count > 0) {
            std::size_t end = begin + stride * (count - 1) + elem;
            if (a.byteOffset + stride * (count - 1) + elem > bv.byteLength || end > buf.data.size())
                fail(field, "reads past the end of its buffer");
        }
        return buf.data.data() + begin;
    }

    int material_index(int gltf_material) {
        if (gltf_material < 0) return -1;
        if (gltf_material >= static_cast<int>(model.materials.size())) fail("materials", "index out of range");
        return gltf_material;
    }

    void add_primitive(const tinygltf::Primitive& prim, const Mat4& m, bool is_wall, Box& box,
                       const std::string& where) {
        int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
        if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
            mode != TINYGLTF_MODE_TRIANGLE_FAN)
            return;  // points and lines carry no area
        auto it = prim.attributes.find("POSITION");
        if (it == prim.attributes.end()) fail(where, "primitive has no POSITION attribute");
        std::size_t nv, vstride;
        int vcomp;
        const unsigned char* vp = access(it->second, TINYGLTF_TYPE_VEC3, nv, vstride, vcomp);
        if (vcomp != TINYGLTF_COMPONENT_TYPE_FLOAT) fail(where, "POSITION must be float");
        std::vector<Vec3> pos(nv);
        for (std::size_t i = 0; i < nv; ++i) {
            float f[3];
            std::memcpy(f, vp + i * vstride, sizeof f);
            Vec3 p(f[0], f[1], f[2]);
            if (!is_finite(p)) fail(where, "POSITION holds a non-finite vertex");
            pos[i] = transform_point(m, p);
            if (!is_finite(pos[i])) fail(where, "transformed vertex is not finite");
        }
        // The wall's vertex normals (NORMAL), in world space: the scan points' normals.
        std::vector<Vec3> nrm;
        auto nit = prim.attributes.find("NORMAL");
        if (is_wall && nit != prim.attributes.end()) {
            std::size_t nn, nstride;
            int ncomp;
            const unsigned char* np = access(nit->second, TINYGLTF_TYPE_VEC3, nn, nstride, ncomp);
            if (ncomp != TINYGLTF_COMPONENT_TYPE_FLOAT) fail(where, "NORMAL must be float");
            if (nn != nv) fail(where, "NORMAL and POSITION differ in count");
            nrm.resize(nv);
            for (std::size_t i = 0; i < nv; ++i) {
                float f[3];
                std::memcpy(f, np + i * nstride, sizeof f);
                Vec3 q = normalize(transform_normal(m, Vec3(f[0], f[1], f[2])));
                if (!is_finite(q)) fail(where, "NORMAL holds a non-finite normal");
                nrm[i] = q;
            }
            wall_has_normals = true;
        }
        std::vector<std::uint32_t> idx;
        if (prim.indices >= 0) {
            std::size_t ni, istride;
            int icomp;
            const unsigned char* ip = access(prim.indices, TINYGLTF_TYPE_SCALAR, ni, istride, icomp);
            idx.resize(ni);
            for (std::size_t i = 0; i < ni; ++i) {
                const unsigned char* q = ip + i * istride;
                if (icomp == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE)
                    idx[i] = *q;
                else if (icomp == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
                    std::uint16_t s;
                    std::memcpy(&s, q, 2);
                    idx[i] = s;
                } else if (icomp == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
                    std::memcpy(&idx[i], q, 4);
                else
                    fail(where, "indices must be unsigned integers");
                if (idx[i] >= nv) fail(where, "index " + std::to_string(idx[i]) + " out of range");
            }
        } else {
            idx.resize(nv);
            for (std::size_t i = 0; i < nv; ++i) idx[i] = static_cast<std::uint32_t>(i);
        }
        std::vector<std::array<std::uint32_t, 3>> tri;
        if (mode == TINYGLTF_MODE_TRIANGLES) {
            for (std::size_t i = 0; i + 2 < idx.size(); i += 3) tri.push_back({idx[i], idx[i + 1], idx[i + 2]});
        } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
            for (std::size_t i = 0; i + 2 < idx.size(); ++i)
                tri.push_back(i % 2 ? std::array<std::uint32_t, 3>{idx[i + 1], idx[i], idx[i + 2]}
                                    : std::array<std::uint32_t, 3>{idx[i], idx[i + 1], idx[i + 2]});
        } else {
            for (std::size_t i = 1; i + 1 < idx.size(); ++i) tri.push_back({idx[0], idx[i], idx[i + 1]});
        }
        // A negative-determinant transform mirrors the mesh: keep the front face outward.
        double det = m[0] * (m[5] * m[10] - m[9] * m[6]) - m[4] * (m[1] * m[10] - m[9] * m[2]) +
                     m[8] * (m[1] * m[6] - m[5] * m[2]);
        int mat = material_index(prim.material);
        for (auto& t : tri) {
            Triangle T = det < 0 ? make_triangle(pos[t[0]], pos[t[2]], pos[t[1]], mat, is_wall)
                                 : make_triangle(pos[t[0]], pos[t[1]], pos[t[2]], mat, is_wall);
            if (!(T.area > 0)) continue;  // degenerate
            box.expand(pos[t[0]]);
            box.expand(pos[t[1]]);
            box.expand(pos[t[2]]);
            (is_wall ? wall : hidden).push_back(T);
            if (is_wall) {
                std::array<Vec3, 3> tn{};
                if (!nrm.empty())
                    tn = det < 0 ? std::array<Vec3, 3>{nrm[t[0]], nrm[t[2]], nrm[t[1]]}
                                 : std::array<Vec3, 3>{nrm[t[0]], nrm[t[1]], nrm[t[2]]};
                wall_normals.push_back(tn);
            }
        }
    }

    // extras.relay_wall_frame of a relay_wall node: {center, normal, up, size}, world coordinates,
    // every key required and no other.
    void read_frame(const tinygltf::Value& v, const std::string& field) {
        if (frame_given) fail(field, "a second relay_wall node gives a frame (one frame per scene)");
        if (!v.IsObject()) fail(field, "must be an object {center, normal, up, size}");
        for (const std::string& k : v.Keys())
            if (k != "center" && k != "normal" && k != "up" && k != "size")
                fail(field + "." + k, "unknown key (known: center, normal, up, size)");
        auto numbers = [&](const std::string& k, int count) {
            if (!v.Has(k)) fail(field + "." + k, "is missing");
            const tinygltf::Value& a = v.Get(k);
            std::vector<double> out;
            if (a.IsArray() && static_cast<int>(a.ArrayLen()) == count)
                for (int i = 0; i < count; ++i)
                    if (a.Get(i).IsNumber() && std::isfinite(a.Get(i).GetNumberAsDouble()))
                        out.push_back(a.Get(i).GetNumberAsDouble());
            if (static_cast<int>(out.size()) != count)
                fail(field + "." + k, "must be an array of " + std::to_string(count) + " finite numbers");
            return out;
        };
        auto c = numbers("center", 3), n = numbers("normal", 3), u = numbers("up", 3), sz = numbers("size", 2);
        frame.center = Vec3(c[0], c[1], c[2]);
        frame.normal = Vec3(n[0], n[1], n[2]);
        frame.up = Vec3(u[0], u[1], u[2]);
        if (!(length(frame.normal) > 0)) fail(field + ".normal", "must be a non-zero vector");
        frame.normal = normalize(frame.normal);
        if (!(length(cross(frame.up, frame.normal)) > 1e-9 * length(frame.up)))
            fail(field + ".up", "must not be parallel to the normal");
        if (!(sz[0] > 0 && sz[1] > 0)) fail(field + ".size", "must be positive");
        frame.size_u = sz[0];
        frame.size_v = sz[1];
        frame_given = true;
    }

    void visit(int node, const Mat4& parent, bool is_wall, int depth) {
        if (node < 0 || node >= static_cast<int>(model.nodes.size()))
            fail("nodes", "index " + std::to_string(node) + " out of range");
        if (depth > 256) fail("nodes", "hierarchy is cyclic or too deep");
        const auto& n = model.nodes[node];
        Mat4 m = mul(parent, local_matrix(n));
        for (int k = 0; k < 16; ++k)
            if (!std::isfinite(m[k])) fail("nodes[" + std::to_string(node) + "]", "transform is not finite");
        bool w = is_wall || n.name == "relay_wall";
        if (n.name == "relay_wall" && n.extras.Has("relay_wall_frame"))
            read_frame(n.extras.Get("relay_wall_frame"), "nodes[" + std::to_string(node) + "].extras.relay_wall_frame");
        if (n.mesh >= 0) {
            if (n.mesh >= static_cast<int>(model.meshes.size()))
                fail("nodes[" + std::to_string(node) + "].mesh", "out of range");
            Box box;
            std::string where = "meshes[" + std::to_string(n.mesh) + "]";
            for (auto& p : model.meshes[n.mesh].primitives) add_primitive(p, m, w, box, where);
            if (!box.empty() && !w) boxes.push_back(box);
        }
        for (int c : n.children) visit(c, m, w, depth + 1);
    }
};

// tinygltf keeps its default for a factor of the wrong JSON type (`"baseColorFactor": 0`, a nested
// array in it): the factors' types are checked on the document itself, so such a file is refused
// instead of rendering white. `glb`: the JSON is the first chunk (12-byte header, 8-byte chunk
// header; tinygltf has checked that layout already).
void check_material_types(const std::string& path, bool glb) {
    std::ifstream f(path, std::ios::binary);
    std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    if (glb) {
        std::uint32_t len = 0;
        if (text.size() < 20) return;
        std::memcpy(&len, text.data() + 12, 4);
        text = text.substr(20, std::min<std::size_t>(len, text.size() - 20));
    }
    auto doc = nlohmann::json::parse(text, nullptr, false);
    if (doc.is_discarded() || !doc.is_object() || !doc.contains("materials")) return;
    const auto& mats = doc["materials"];
    if (!mats.is_array()) throw InputError(path + ": materials", "must be an array");
    auto numbers = [&](const nlohmann::json& v, std::size_t n, const std::string& where) {
        if (n == 1 ? !v.is_number() : !(v.is_array() && v.size() == n && std::all_of(v.begin(), v.end(), [](auto& e) {
                                            return e.is_number();
                                        })))
            throw InputError(where,
                             n == 1 ? "must be a number" : "must be an array of " + std::to_string(n) + " numbers");
    };
    for (std::size_t i = 0; i < mats.size(); ++i) {
        const auto& m = mats[i];
        std::string where = path + ": materials[" + std::to_string(i) + "]";
        if (!m.is_object()) throw InputError(where, "must be an object");
        if (m.contains("emissiveFactor")) numbers(m["emissiveFactor"], 3, where + ".emissiveFactor");
        if (!m.contains("pbrMetallicRoughness")) continue;
        const auto& pbr = m["pbrMetallicRoughness"];
        where += ".pbrMetallicRoughness";
        if (!pbr.is_object()) throw InputError(where, "must be an object");
        if (pbr.contains("baseColorFactor")) numbers(pbr["baseColorFactor"], 4, where + ".baseColorFactor");
        if (pbr.contains("metallicFactor")) numbers(pbr["metallicFactor"], 1, where + ".metallicFactor");
        if (pbr.contains("roughnessFactor")) numbers(pbr["roughnessFactor"], 1, where + ".roughnessFactor");
    }
}

bool is_glb(const std::string& path) {
    return path.size() >= 4 &&
           (path.compare(path.size() - 4, 4, ".glb") == 0 || path.compare(path.size() - 4, 4, ".GLB") == 0);
}

// The parsed file; InputError for a file that cannot be opened or that tinygltf reports malformed.
tinygltf::Model read_model(const std::string& path, bool glb) {
    {
        std::ifstream f(path, std::ios::binary);
        if (!f) throw InputError(path, "cannot open the glTF scene file");
    }
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(ignore_images, nullptr);
    tinygltf::Model model;
    std::string err, warn;
    bool ok;
    try {
        ok = glb ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                 : loader.LoadASCIIFromFile(&model, &err, &warn, path);
    } catch (const std::exception& e) { throw InputError(path, std::string("malformed glTF: ") + e.what()); }
    // tinygltf reports some violations (a baseColorFactor without 4 values) in `err` and goes on
    // with the default: any error it reports fails the load.
    if (!ok || !err.empty()) {
        std::string e = err;
        std::replace(e.begin(), e.end(), '\n', ' ');
        while (!e.empty() && e.back() == ' ') e.pop_back();
        throw InputError(path, "malformed glTF" + (e.empty() ? std::string() : ": " + e));
    }
    return model;
}

// The nodes to start from: the default scene's (the first scene's when none is default), or,
// without scenes, every node that is no other node's child.
std::vector<int> root_nodes(const tinygltf::Model& model) {
    if (!model.scenes.empty()) {
        int si = model.defaultScene >= 0 && model.defaultScene < static_cast<int>(model.scenes.size())
                     ? model.defaultScene
                     : 0;
        return model.scenes[si].nodes;
    }
    std::vector<int> roots;
    std::vector<bool> child(model.nodes.size(), false);
    for (auto& n : model.nodes)
        for (int c : n.children)
            if (c >= 0 && c < static_cast<int>(child.size())) child[c] = true;
    for (std::size_t i = 0; i < model.nodes.size(); ++i)
        if (!child[i]) roots.push_back(static_cast<int>(i));
    return roots;
}

// glTF material `mi`. glTF 2.0 bounds every factor to [0, 1] (baseColorFactor: 4 values): a value
// outside is an InputError naming the material and the factor, never clamped (an albedo above 1
// creates energy).
Material convert_material(const tinygltf::Material& gm, std::size_t mi, const std::string& path) {
    Material m;
    m.name = gm.name;
    const auto& pbr = gm.pbrMetallicRoughness;
    const std::string where =
        path + ": materials[" + std::to_string(mi) + "]" + (gm.name.empty() ? "" : " \"" + gm.name + "\"");
    auto unit = [&](double v, const std::string& factor) {
        if (!(v >= 0.0 && v <= 1.0))
            throw InputError(where + "." + factor, "value " + std::to_string(v) + " is outside [0, 1] (glTF 2.0)");
        return v;
    };
    if (pbr.baseColorFactor.size() != 4)
        throw InputError(where + ".pbrMetallicRoughness.baseColorFactor",
                         "needs 4 values (RGBA), found " + std::to_string(pbr.baseColorFactor.size()));
    for (std::size_t k = 0; k < 4; ++k)
        unit(pbr.baseColorFactor[k], "pbrMetallicRoughness.baseColorFactor[" + std::to_string(k) + "]");
    for (std::size_t k = 0; k < gm.emissiveFactor.size(); ++k)
        unit(gm.emissiveFactor[k], "emissiveFactor[" + std::to_string(k) + "]");
    m.albedo = (pbr.baseColorFactor[0] + pbr.baseColorFactor[1] + pbr.baseColorFactor[2]) / 3.0;
    m.metallic = unit(pbr.metallicFactor, "pbrMetallicRoughness.metallicFactor");
    double rough = unit(pbr.roughnessFactor, "pbrMetallicRoughness.roughnessFactor");
    m.alpha = std::max(rough * rough, 1e-3);
    m.two_sided = gm.doubleSided;
    return m;
}

// The wall's frame from the relay_wall node's triangles: area-weighted centre and normal, up the
// y axis (z when the normal is near y), and the extent of the vertices along u and v.
void derive_wall_frame(const std::vector<Triangle>& tris, const std::string& path, WallSpec& wall) {
    Vec3 c, n;
    double A = 0;
    for (auto& t : tris) {
        c += (t.p0 + (t.e1 + t.e2) / 3.0) * t.area;
        n += t.n * t.area;
        A += t.area;
    }
    c = c / A;
    n = normalize(n);
    if (!(length(n) > 0.5)) throw InputError(path + ": relay_wall", "wall geometry has no consistent normal");
    Vec3 up(0, 1, 0);
    if (std::abs(dot(up, n)) > 0.9) up = Vec3(0, 0, 1);
    wall.center = c;
    wall.normal = n;
    wall.up = up;
    Vec3 u = wall.u(), v = wall.v();
    double mu = 0, mv = 0;
    for (auto& t : tris)
        for (const Vec3& p : {t.p0, t.p0 + t.e1, t.p0 + t.e2}) {
            mu = std::max(mu, std::abs(dot(p - c, u)));
            mv = std::max(mv, std::abs(dot(p - c, v)));
        }
    wall.size_u = 2 * mu;
    wall.size_v = 2 * mv;
}

// The wall mesh lies in the plane of the frame: every vertex within 1e-6 m per metre of extent
// (at least 1 m) of it.
bool wall_in_frame_plane(const std::vector<Triangle>& tris, const WallSpec& wall) {
    const Vec3 n = normalize(wall.normal);
    const double tol = 1e-6 * std::max({1.0, wall.size_u, wall.size_v});
    for (auto& t : tris)
        for (const Vec3& p : {t.p0, t.p0 + t.e1, t.p0 + t.e2})
            if (std::abs(dot(p - wall.center, n)) > tol) return false;
    return true;
}

}  // namespace

Scene Scene::load_gltf(const std::string& path, WallSpec& wall, bool wall_given) {
    const bool glb = is_glb(path);
    tinygltf::Model model = read_model(path, glb);
    check_material_types(path, glb);
    Loader L{model, path, {}, {}, {}, false, {}, false, {}};
    for (int r : root_nodes(model)) L.visit(r, identity(), false, 0);
    if (L.hidden.empty()) throw InputError(path, "the scene has no hidden triangles (meshes with area)");

    Scene s;
    s.source_ = path;
    // Materials: glTF's, then a default (glTF's default material), then the wall's.
    for (std::size_t mi = 0; mi < model.materials.size(); ++mi)
        s.materials_.push_back(convert_material(model.materials[mi], mi, path));
    int default_mat = static_cast<int>(s.materials_.size());
    Material def;
    def.name = "default";
    def.albedo = 1.0;
    def.metallic = 1.0;  // glTF's default material: metallic 1, roughness 1
    def.alpha = 1.0;
    s.materials_.push_back(def);

    if (!L.wall.empty() && !wall_given) {
        if (L.frame_given) {
            double albedo = wall.albedo;
            wall = L.frame;
            wall.albedo = albedo;
        } else {
            derive_wall_frame(L.wall, path, wall);
        }
    }
    Material wm;
    wm.name = "relay_wall";
    wm.albedo = wall.albedo;
    s.materials_.push_back(wm);
    int wall_mat = static_cast<int>(s.materials_.size() - 1);
    s.wall_ = wall;

    for (auto& t : L.hidden) {
        if (t.material < 0) t.material = default_mat;
        s.tris_.push_back(t);
    }
    s.hidden_count_ = s.tris_.size();
    if (L.wall.empty()) {
        append_wall_quad(s.tris_, wall, wall_mat);
    } else {
        s.wall_mesh_ = true;
        for (std::size_t i = 0; i < L.wall.size(); ++i) {
            Triangle t = L.wall[i];
            t.material = wall_mat;
            // The wall reflects towards the hidden side; faces edge-on to the normal keep their winding.
            if (dot(t.n, wall.normal) < -1e-6) t.n = -t.n;
            s.tris_.push_back(t);
        }
        s.wall_planar_ = wall_in_frame_plane(L.wall, wall);
        if (L.wall_has_normals) s.wall_normals_ = std::move(L.wall_normals);
    }
    s.boxes_ = std::move(L.boxes);
    s.build();
    return s;
}

}  // namespace nlos::render
