// A stroke font for thin-plate letters and digits, and the filling of stroked centrelines into
// non-overlapping planar pieces.
//
// A glyph is a set of centreline polylines (arcs are pre-flattened) in a box of height 1 and the
// glyph's width; the filled glyph is the union of all points within half the stroke width of a
// centreline (round caps and joins). The union is built exactly once per point of the plane,
// so no two output pieces overlap: a renderer that samples points by area never counts a
// crossing of strokes twice.
#pragma once
#include <string>
#include <vector>

namespace nlos::scenes {

struct P2 {
    double x = 0, y = 0;
};

struct Glyph {
    double width = 0;                      // centreline box width (height is 1)
    std::vector<std::vector<P2>> strokes;  // a single-point stroke is a dot
};

// The glyph of character c, or nullptr. Supported: A-Z, 0-9, i and space.
const Glyph* find_glyph(char c);
std::string supported_characters();

// A horizontal trapezoid: bottom edge [xl0, xr0] at y0, top edge [xl1, xr1] at y1 (y0 < y1).
struct Trapezoid {
    double y0, y1, xl0, xr0, xl1, xr1;
    double area() const { return 0.5 * ((xr0 - xl0) + (xr1 - xl1)) * (y1 - y0); }
};

// Fills the union of capsules of `radius` around the given polylines (coordinates in metres):
// the shape is sampled on horizontal lines `dy` apart; between two lines each connected piece
// becomes a trapezoid when its middle line confirms it within `tol`, else the band is halved
// (horizontal edges, pieces splitting or joining); runs of trapezoids whose sides stay within
// `tol` of a straight line are merged. Every output vertex lies on the true boundary and the
// sides stay within about tol + dy^2 / (8 radius) of it, so the area differs from the exact
// union's by at most about the perimeter times that.
std::vector<Trapezoid> fill_strokes(const std::vector<std::vector<P2>>& strokes, double radius, double dy, double tol);

// The sampling step and merge tolerance the text generator uses for letters of `height` with
// strokes of `stroke_width`: dy = min(height / 400, stroke_width / 16), tol = dy / 20, far below
// the centimetre resolution of NLOS reconstructions and within 0.3% of the exact area.
struct FillStep {
    double dy, tol;
};
FillStep fill_step(double height, double stroke_width);

}  // namespace nlos::scenes
