#include "render/scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <mutex>

#include "core/error.h"

namespace nlos::render {

Vec3 WallSpec::v() const {
    Vec3 n = normalize(normal);
    Vec3 v = up - n * dot(up, n);
    return normalize(v);
}
Vec3 WallSpec::u() const { return normalize(cross(v(), normalize(normal))); }

void Box::expand(const Vec3& p) {
    for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], p[k]);
        hi[k] = std::max(hi[k], p[k]);
    }
}
double Box::min_distance(const Vec3& p) const {
    double s = 0;
    for (int k = 0; k < 3; ++k) {
        double d = std::max({lo[k] - p[k], 0.0, p[k] - hi[k]});
        s += d * d;
    }
    return std::sqrt(s);
}
double Box::max_distance(const Vec3& p) const {
    double s = 0;
    for (int k = 0; k < 3; ++k) {
        double d = std::max(std::abs(p[k] - lo[k]), std::abs(p[k] - hi[k]));
        s += d * d;
    }
    return std::sqrt(s);
}

namespace {

std::mutex g_embree_mutex;
std::string g_embree_error;

void embree_error(void*, RTCError code, const char* str) {
    std::lock_guard<std::mutex> lock(g_embree_mutex);
    g_embree_error = "Embree error " + std::to_string(static_cast<int>(code)) + ": " + (str ? str : "");
}

void check_embree(const char* what) {
    RTCError e = rtcGetDeviceError(embree_device());
    if (e != RTC_ERROR_NONE) {
        std::lock_guard<std::mutex> lock(g_embree_mutex);
        throw Error(std::string(what) + ": " + g_embree_error);
    }
}

}  // namespace

RTCDevice embree_device() {
    static RTCDevice dev = [] {
        RTCDevice d = rtcNewDevice(nullptr);
        if (!d) throw Error("cannot create the Embree device");
        rtcSetDeviceErrorFunction(d, embree_error, nullptr);
        return d;
    }();
    return dev;
}

Scene::Scene(Scene&& o) noexcept { *this = std::move(o); }
Scene& Scene::operator=(Scene&& o) noexcept {
    if (this != &o) {
        if (scene_) rtcReleaseScene(scene_);
        tris_ = std::move(o.tris_);
        hidden_count_ = o.hidden_count_;
        alias_p_ = std::move(o.alias_p_);
        alias_i_ = std::move(o.alias_i_);
        hidden_area_ = o.hidden_area_;
        materials_ = std::move(o.materials_);
        boxes_ = std::move(o.boxes_);
        wall_ = o.wall_;
        wall_mesh_ = o.wall_mesh_;
        wall_planar_ = o.wall_planar_;
        wall_normals_ = std::move(o.wall_normals_);
        source_ = std::move(o.source_);
        scene_ = o.scene_;
        o.scene_ = nullptr;
    }
    return *this;
}
Scene::~Scene() {
    if (scene_) rtcReleaseScene(scene_);
}

Triangle make_triangle(const Vec3& a, const Vec3& b, const Vec3& c, int material, bool wall) {
    Triangle t;
    t.p0 = a;
    t.e1 = b - a;
    t.e2 = c - a;
    Vec3 cr = cross(t.e1, t.e2);
    t.area = 0.5 * length(cr);
    t.n = normalize(cr);
    t.material = material;
    t.wall = wall;
    return t;
}

void append_wall_quad(std::vector<Triangle>& tris, const WallSpec& w, int material) {
    Vec3 u = w.u() * (0.5 * w.size_u), v = w.v() * (0.5 * w.size_v), c = w.center;
    Vec3 a = c - u - v, b = c + u - v, cc = c + u + v, d = c - u + v;
    // Wound so that cross(e1, e2) points along the wall normal (u x v = n).
    tris.push_back(make_triangle(a, b, cc, material, true));
    tris.push_back(make_triangle(a, cc, d, material, true));
}

Scene Scene::from_triangles(std::vector<Triangle> hidden, std::vector<Material> materials, std::vector<Box> boxes,
                            const WallSpec& wall) {
    Scene s;
    s.wall_ = wall;
    s.tris_ = std::move(hidden);
    for (auto& t : s.tris_) t.wall = false;
    s.hidden_count_ = s.tris_.size();
    s.materials_ = std::move(materials);
    Material wm;
    wm.name = "relay_wall";
    wm.albedo = wall.albedo;
    s.materials_.push_back(wm);
    append_wall_quad(s.tris_, wall, static_cast<int>(s.materials_.size() - 1));
    s.boxes_ = std::move(boxes);
    if (s.boxes_.empty()) {
        Box b;
        for (std::size_t i = 0; i < s.hidden_count_; ++i) {
            auto& t = s.tris_[i];
            b.expand(t.p0);
            b.expand(t.p0 + t.e1);
            b.expand(t.p0 + t.e2);
        }
        if (!b.empty()) s.boxes_.push_back(b);
    }
    s.source_ = "(triangles)";
    s.build();
    return s;
}

void Scene::build() {
    hidden_area_ = 0;
    for (std::size_t i = 0; i < hidden_count_; ++i) hidden_area_ += tris_[i].area;
    // Walker / Vose alias table over the triangle areas.
    const std::size_t n = hidden_count_;
    alias_p_.assign(n, 1.0);
    alias_i_.resize(n);
    std::vector<double> q(n);
    std::vector<std::uint32_t> small, large;
    for (std::size_t i = 0; i < n; ++i) {
        alias_i_[i] = static_cast<std::uint32_t>(i);
        q[i] = hidden_area_ > 0 ? tris_[i].area * n / hidden_area_ : 1.0;
        (q[i] < 1.0 ? small : large).push_back(static_cast<std::uint32_t>(i));
    }
    while (!small.empty() && !large.empty()) {
        std::uint32_t s = small.back(), l = large.back();
        small.pop_back();
        alias_p_[s] = q[s];
        alias_i_[s] = l;
        q[l] -= 1.0 - q[s];
        if (q[l] < 1.0) {
            large.pop_back();
            small.push_back(l);
        }
    }
    for (auto i : small) alias_p_[i] = 1.0;  // rounding leftovers
    for (auto i : large) alias_p_[i] = 1.0;
    RTCDevice dev = embree_device();
    scene_ = rtcNewScene(dev);
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
    RTCGeometry geom = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), 3 * tris_.size()));
    auto* ib = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), tris_.size()));
    if (!vb || !ib) check_embree("allocating geometry buffers");
    for (std::size_t i = 0; i < tris_.size(); ++i) {
        const Triangle& t = tris_[i];
        Vec3 p[3] = {t.p0, t.p0 + t.e1, t.p0 + t.e2};
        for (int k = 0; k < 3; ++k) {
            vb[9 * i + 3 * k + 0] = static_cast<float>(p[k].x);
            vb[9 * i + 3 * k + 1] = static_cast<float>(p[k].y);
            vb[9 * i + 3 * k + 2] = static_cast<float>(p[k].z);
            ib[3 * i + k] = static_cast<unsigned>(3 * i + k);
        }
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometry(scene_, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(scene_);
    check_embree("building the Embree scene");
}

bool Scene::intersect(const Vec3& o, const Vec3& d, double tnear, double tfar, Hit& hit) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    rh.ray.org_x = static_cast<float>(o.x);
    rh.ray.org_y = static_cast<float>(o.y);
    rh.ray.org_z = static_cast<float>(o.z);
    rh.ray.dir_x = static_cast<float>(d.x);
    rh.ray.dir_y = static_cast<float>(d.y);
    rh.ray.dir_z = static_cast<float>(d.z);
    rh.ray.tnear = static_cast<float>(tnear);
    rh.ray.tfar = static_cast<float>(tfar);
    rh.ray.time = 0;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.Ng_x = rh.hit.Ng_y = rh.hit.Ng_z = 0;
    rh.hit.u = rh.hit.v = 0;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene_, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
    hit.t = rh.ray.tfar;
    hit.prim = rh.hit.primID;
    // The point from the triangle's own (double) parametrisation, not o + t*d in float.
    const Triangle& t = tris_[hit.prim];
    hit.p = t.p0 + t.e1 * rh.hit.u + t.e2 * rh.hit.v;
    hit.t = length(hit.p - o);
    return true;
}

bool Scene::occluded(const Vec3& o, const Vec3& d, double tnear, double tfar) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay r;
    r.org_x = static_cast<float>(o.x);
    r.org_y = static_cast<float>(o.y);
    r.org_z = static_cast<float>(o.z);
    r.dir_x = static_cast<float>(d.x);
    r.dir_y = static_cast<float>(d.y);
    r.dir_z = static_cast<float>(d.z);
    r.tnear = static_cast<float>(tnear);
    r.tfar = static_cast<float>(tfar);
    r.time = 0;
    r.mask = 0xFFFFFFFFu;
    r.id = 0;
    r.flags = 0;
    rtcOccluded1(scene_, &ctx, &r);
    return r.tfar < 0;  // Embree sets tfar to -inf on a hit
}

Vec3 Scene::sample_hidden(double u0, double u1, std::uint32_t& prim) const {
    double x = u0 * static_cast<double>(hidden_count_);
    std::size_t slot = std::min(static_cast<std::size_t>(x), hidden_count_ - 1);
    double f = x - static_cast<double>(slot), keep = alias_p_[slot];
    std::size_t i;
    double r;
    if (f < keep) {
        i = slot;
        r = f / keep;
    } else {
        i = alias_i_[slot];
        r = (f - keep) / (1.0 - keep);
    }
    r = std::clamp(r, 0.0, 1.0 - 1e-16);
    // Uniform point in the triangle (Shirley's square-root map).
    double su = std::sqrt(r);
    double b1 = 1 - su, b2 = u1 * su;
    prim = static_cast<std::uint32_t>(i);
    const Triangle& t = tris_[i];
    return t.p0 + t.e1 * (1 - b1 - b2) + t.e2 * b2;
}

Box Scene::hidden_bounds() const {
    Box b;
    for (auto& x : boxes_) {
        b.expand(x.lo);
        b.expand(x.hi);
    }
    return b;
}

Box Scene::all_bounds() const {
    Box b = hidden_bounds();
    for (std::size_t i = hidden_count_; i < tris_.size(); ++i) {
        b.expand(tris_[i].p0);
        b.expand(tris_[i].p0 + tris_[i].e1);
        b.expand(tris_[i].p0 + tris_[i].e2);
    }
    return b;
}

}  // namespace nlos::render
