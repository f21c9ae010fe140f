#include "render/wall_surface.h"

#include <algorithm>
#include <cmath>

namespace nlos::render {

namespace {

constexpr double kInside = 1e-12;  // barycentric slack: points on an edge belong to its triangles

}  // namespace

WallSurface::WallSurface(const Scene& scene) : scene_(scene) {
    const WallSpec& w = scene.wall();
    c_ = w.center;
    n_ = normalize(w.normal);
    u_ = w.u();
    v_ = w.v();
    const auto& all = scene.triangles();
    double a_hi = -1e300, b_hi = -1e300;
    a_lo_ = b_lo_ = 1e300;
    for (std::size_t i = scene.hidden_triangle_count(); i < all.size(); ++i) {
        const Triangle& t = all[i];
        Vec3 p[3] = {t.p0, t.p0 + t.e1, t.p0 + t.e2};
        Tri2 q;
        q.a0 = dot(p[0] - c_, u_);
        q.b0 = dot(p[0] - c_, v_);
        q.a1 = dot(p[1] - c_, u_);
        q.b1 = dot(p[1] - c_, v_);
        q.a2 = dot(p[2] - c_, u_);
        q.b2 = dot(p[2] - c_, v_);
        double area2 = (q.a1 - q.a0) * (q.b2 - q.b0) - (q.a2 - q.a0) * (q.b1 - q.b0);
        // Edge-on to the normal (|cos| below 1e-9): no line along the normal meets it.
        if (!(std::abs(area2) > 2e-9 * t.area)) continue;
        q.inv_area2 = 1.0 / area2;
        q.prim = static_cast<std::uint32_t>(i);
        tris_.push_back(q);
        a_lo_ = std::min({a_lo_, q.a0, q.a1, q.a2});
        b_lo_ = std::min({b_lo_, q.b0, q.b1, q.b2});
        a_hi = std::max({a_hi, q.a0, q.a1, q.a2});
        b_hi = std::max({b_hi, q.b0, q.b1, q.b2});
    }
    if (tris_.empty()) return;
    // About two triangles per cell, at most 1024 x 1024 cells.
    double side = std::sqrt(static_cast<double>(tris_.size()) / 2.0);
    na_ = static_cast<std::size_t>(std::clamp(std::ceil(side), 1.0, 1024.0));
    nb_ = na_;
    cell_a_ = std::max((a_hi - a_lo_) / static_cast<double>(na_), 1e-12);
    cell_b_ = std::max((b_hi - b_lo_) / static_cast<double>(nb_), 1e-12);
    auto cell_range = [&](double lo, double hi, double origin, double cell, std::size_t n, std::size_t& i0,
                          std::size_t& i1) {
        double e = 1e-9 * cell;  // a point on a cell boundary may land in either neighbour
        i0 = static_cast<std::size_t>(std::clamp(std::floor((lo - e - origin) / cell), 0.0, double(n - 1)));
        i1 = static_cast<std::size_t>(std::clamp(std::floor((hi + e - origin) / cell), 0.0, double(n - 1)));
    };
    std::vector<std::uint32_t> count(na_ * nb_ + 1, 0);
    for (int pass = 0; pass < 2; ++pass) {
        if (pass == 1) {
            cell_start_.assign(na_ * nb_ + 1, 0);
            for (std::size_t k = 0; k < na_ * nb_; ++k) cell_start_[k + 1] = cell_start_[k] + count[k];
            cell_tris_.resize(cell_start_.back());
            std::fill(count.begin(), count.end(), 0);
        }
        for (std::uint32_t k = 0; k < tris_.size(); ++k) {
            const Tri2& q = tris_[k];
            std::size_t ia0, ia1, ib0, ib1;
            cell_range(std::min({q.a0, q.a1, q.a2}), std::max({q.a0, q.a1, q.a2}), a_lo_, cell_a_, na_, ia0, ia1);
            cell_range(std::min({q.b0, q.b1, q.b2}), std::max({q.b0, q.b1, q.b2}), b_lo_, cell_b_, nb_, ib0, ib1);
            for (std::size_t ia = ia0; ia <= ia1; ++ia)
                for (std::size_t ib = ib0; ib <= ib1; ++ib) {
                    std::size_t cell = ia * nb_ + ib;
                    if (pass == 1) cell_tris_[cell_start_[cell] + count[cell]] = k;
                    ++count[cell];
                }
        }
    }
}

WallPoint WallSurface::point_at(const Tri2& q, double l1, double l2) const {
    const Triangle& t = scene_.triangles()[q.prim];
    WallPoint w;
    w.prim = q.prim;
    w.p = t.p0 + t.e1 * l1 + t.e2 * l2;
    w.depth = dot(w.p - c_, n_);
    w.n = t.n;
    const auto& vn = scene_.wall_vertex_normals();
    if (!vn.empty()) {
        const auto& nn = vn[q.prim - scene_.hidden_triangle_count()];
        Vec3 s = nn[0] * (1 - l1 - l2) + nn[1] * l1 + nn[2] * l2;
        if (length(s) > 1e-6) {
            s = normalize(s);
            w.n = dot(s, t.n) < 0 ? -s : s;  // the side the triangle faces: the hidden side
        }
    }
    return w;
}

template <class Better>
bool WallSurface::search(const Vec3& q, Better better, WallPoint& out) const {
    if (tris_.empty()) return false;
    const double a = dot(q - c_, u_), b = dot(q - c_, v_);
    double fa = std::floor((a - a_lo_) / cell_a_), fb = std::floor((b - b_lo_) / cell_b_);
    // Points just outside the bounds (by rounding) still test the border cells.
    if (fa < -1 || fb < -1 || fa > double(na_) || fb > double(nb_)) return false;
    std::size_t ia = static_cast<std::size_t>(std::clamp(fa, 0.0, double(na_ - 1)));
    std::size_t ib = static_cast<std::size_t>(std::clamp(fb, 0.0, double(nb_ - 1)));
    std::size_t cell = ia * nb_ + ib;
    bool found = false;
    for (std::uint32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
        const Tri2& t = tris_[cell_tris_[k]];
        double l1 = ((a - t.a0) * (t.b2 - t.b0) - (t.a2 - t.a0) * (b - t.b0)) * t.inv_area2;
        double l2 = ((t.a1 - t.a0) * (b - t.b0) - (a - t.a0) * (t.b1 - t.b0)) * t.inv_area2;
        if (l1 < -kInside || l2 < -kInside || 1 - l1 - l2 < -kInside) continue;
        l1 = std::clamp(l1, 0.0, 1.0);
        l2 = std::clamp(l2, 0.0, 1.0 - l1);
        WallPoint w = point_at(t, l1, l2);
        if (!found || better(w, out) || (!better(out, w) && w.prim < out.prim)) out = w;
        found = true;
    }
    return found;
}

bool WallSurface::front(const Vec3& q, WallPoint& out) const {
    return search(
        q, [](const WallPoint& x, const WallPoint& y) { return x.depth > y.depth; }, out);
}

bool WallSurface::nearest(const Vec3& q, WallPoint& out) const {
    const double dq = dot(q - c_, n_);
    return search(
        q,
        [dq](const WallPoint& x, const WallPoint& y) {
            double ex = std::abs(x.depth - dq), ey = std::abs(y.depth - dq);
            return ex < ey || (ex == ey && x.depth > y.depth);
        },
        out);
}

}  // namespace nlos::render
