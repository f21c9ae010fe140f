// The relay wall's surface seen along its frame normal: where the scan points of a wall that is not
// a plane lie (render/config.h make_scan). Every wall triangle of the scene is projected onto the
// frame's (u, v) plane and bucketed on a uniform grid; the wall points on the line through a point
// parallel to the normal are then found exactly, in double precision, edges included (a point on
// the edge shared by two triangles belongs to both), on the triangles as the scene stores them.
// Triangles edge-on to the normal (a step's riser) are never met by such a line.
#pragma once
#include <cstdint>
#include <vector>

#include "core/vec.h"
#include "render/scene.h"

namespace nlos::render {

struct WallPoint {
    Vec3 p;              // on the wall triangle (its own parametrisation p0 + e1 b1 + e2 b2)
    Vec3 n;              // unit: the interpolated vertex normals, else the face normal; on the hidden side
    double depth = 0;    // coordinate along the frame normal, from the frame's centre
    std::uint32_t prim;  // index into Scene::triangles()
};

class WallSurface {
public:
    explicit WallSurface(const Scene& scene);
    // The wall point on the line through q parallel to the frame normal with the largest depth:
    // the one the hidden scene sees first. False when the line meets no wall triangle. Ties
    // (shared edges) go to the lowest triangle index.
    bool front(const Vec3& q, WallPoint& out) const;
    // The wall point on that line nearest to q (ties: the front one). False as front().
    bool nearest(const Vec3& q, WallPoint& out) const;

private:
    struct Tri2 {
        double a0, b0, a1, b1, a2, b2;  // frame coordinates (u, v) of the vertices
        double inv_area2;               // 1 / twice the signed projected area
        std::uint32_t prim;
    };
    template <class Better>
    bool search(const Vec3& q, Better better, WallPoint& out) const;
    WallPoint point_at(const Tri2& t, double l1, double l2) const;

    const Scene& scene_;
    Vec3 c_, u_, v_, n_;
    std::vector<Tri2> tris_;
    double a_lo_ = 0, b_lo_ = 0, cell_a_ = 1, cell_b_ = 1;
    std::size_t na_ = 0, nb_ = 0;
    std::vector<std::uint32_t> cell_start_, cell_tris_;  // CSR: the triangles overlapping each cell
};

}  // namespace nlos::render
