#include "scenes/stroke_font.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>

#include "core/error.h"
#include "core/units.h"

namespace nlos::scenes {

namespace {

// Builds one centreline: straight lines between points, elliptic arcs flattened to <= 5 degrees.
class Path {
public:
    Path& m(double x, double y) { return add(x, y); }
    Path& l(double x, double y) { return add(x, y); }
    // Arc of the ellipse centred (cx, cy) with radii (rx, ry) from angle a0 to a1 (degrees,
    // counter-clockwise if a1 > a0, clockwise otherwise).
    Path& arc(double cx, double cy, double rx, double ry, double a0, double a1) {
        int n = std::max(2, static_cast<int>(std::ceil(std::abs(a1 - a0) / 5.0)));
        for (int k = 0; k <= n; ++k) {
            double a = (a0 + (a1 - a0) * k / n) * kPi / 180.0;
            add(cx + rx * std::cos(a), cy + ry * std::sin(a));
        }
        return *this;
    }
    std::vector<P2> pts;

private:
    Path& add(double x, double y) {
        if (pts.empty() || std::abs(pts.back().x - x) > 1e-12 || std::abs(pts.back().y - y) > 1e-12)
            pts.push_back({x, y});
        return *this;
    }
};

std::map<char, Glyph> make_font() {
    std::map<char, Glyph> f;
    auto G = [&](char c, double w, std::vector<Path> paths) {
        Glyph g;
        g.width = w;
        for (auto& p : paths) {
            for (auto& q : p.pts)
                if (q.x < -1e-9 || q.x > w + 1e-9 || q.y < -1e-9 || q.y > 1 + 1e-9)
                    throw Error(std::string("stroke font: glyph '") + c + "' leaves its box");
            g.strokes.push_back(p.pts);
        }
        f[c] = g;
    };
    using P = Path;
    G('0', 0.6, {P().arc(0.3, 0.5, 0.3, 0.5, 0, 360)});
    G('1', 0.6, {P().m(0.1, 0.8).l(0.3, 1).l(0.3, 0), P().m(0.05, 0).l(0.55, 0)});
    G('2', 0.6, {P().arc(0.3, 0.7, 0.3, 0.3, 160, -40).l(0, 0).l(0.6, 0)});
    G('3', 0.6, {P().arc(0.3, 0.75, 0.28, 0.25, 150, -90).arc(0.3, 0.25, 0.3, 0.25, 90, -150)});
    G('4', 0.6, {P().m(0.45, 0).l(0.45, 1).l(0, 0.3).l(0.6, 0.3)});
    G('5', 0.6, {P().m(0.55, 1).l(0.05, 1).arc(0.3, 0.3, 0.3, 0.3, 125, -150)});
    G('6', 0.6, {P().arc(0.3, 0.3, 0.3, 0.3, 0, 360), P().arc(0.6, 0.3, 0.6, 0.7, 90, 180)});
    G('7', 0.6, {P().m(0, 1).l(0.6, 1).l(0.2, 0)});
    G('8', 0.6, {P().arc(0.3, 0.77, 0.25, 0.23, 0, 360), P().arc(0.3, 0.27, 0.3, 0.27, 0, 360)});
    G('9', 0.6, {P().arc(0.3, 0.7, 0.3, 0.3, 0, 360), P().arc(0, 0.7, 0.6, 0.7, 0, -90)});
    G('A', 0.6, {P().m(0, 0).l(0.3, 1).l(0.6, 0), P().m(0.12, 0.35).l(0.48, 0.35)});
    G('B', 0.6,
      {P().m(0, 0).l(0, 1).l(0.33, 1).arc(0.33, 0.75, 0.24, 0.25, 90, -90).l(0, 0.5),
       P().m(0, 0.5).l(0.36, 0.5).arc(0.36, 0.25, 0.24, 0.25, 90, -90).l(0, 0)});
    G('C', 0.6, {P().arc(0.3, 0.5, 0.3, 0.5, 50, 310)});
    G('D', 0.6, {P().m(0, 0).l(0, 1).l(0.2, 1).arc(0.2, 0.5, 0.4, 0.5, 90, -90).l(0, 0)});
    G('E', 0.55, {P().m(0.55, 1).l(0, 1).l(0, 0).l(0.55, 0), P().m(0, 0.5).l(0.42, 0.5)});
    G('F', 0.55, {P().m(0.55, 1).l(0, 1).l(0, 0), P().m(0, 0.5).l(0.42, 0.5)});
    G('G', 0.6, {P().arc(0.3, 0.5, 0.3, 0.5, 50, 360).l(0.35, 0.5)});
    G('H', 0.6, {P().m(0, 0).l(0, 1), P().m(0.6, 0).l(0.6, 1), P().m(0, 0.5).l(0.6, 0.5)});
    G('I', 0.0, {P().m(0, 0).l(0, 1)});
    G('J', 0.6, {P().m(0.6, 1).l(0.6, 0.3).arc(0.3, 0.3, 0.3, 0.3, 0, -180)});
    G('K', 0.6, {P().m(0, 0).l(0, 1), P().m(0.6, 1).l(0, 0.35), P().m(0.22, 0.588).l(0.6, 0)});
    G('L', 0.55, {P().m(0, 1).l(0, 0).l(0.55, 0)});
    G('M', 0.8, {P().m(0, 0).l(0, 1).l(0.4, 0.3).l(0.8, 1).l(0.8, 0)});
    G('N', 0.6, {P().m(0, 0).l(0, 1).l(0.6, 0).l(0.6, 1)});
    G('O', 0.7, {P().arc(0.35, 0.5, 0.35, 0.5, 0, 360)});
    G('P', 0.6, {P().m(0, 0).l(0, 1).l(0.35, 1).arc(0.35, 0.75, 0.25, 0.25, 90, -90).l(0, 0.5)});
    G('Q', 0.7, {P().arc(0.35, 0.5, 0.35, 0.5, 0, 360), P().m(0.42, 0.28).l(0.7, 0)});
    G('R', 0.6,
      {P().m(0, 0).l(0, 1).l(0.35, 1).arc(0.35, 0.75, 0.25, 0.25, 90, -90).l(0, 0.5), P().m(0.3, 0.5).l(0.6, 0)});
    G('S', 0.6, {P().arc(0.3, 0.75, 0.3, 0.25, 20, 270).arc(0.3, 0.25, 0.3, 0.25, 90, -160)});
    G('T', 0.6, {P().m(0, 1).l(0.6, 1), P().m(0.3, 1).l(0.3, 0)});
    G('U', 0.6, {P().m(0, 1).l(0, 0.3).arc(0.3, 0.3, 0.3, 0.3, 180, 360).l(0.6, 1)});
    G('V', 0.6, {P().m(0, 1).l(0.3, 0).l(0.6, 1)});
    G('W', 0.8, {P().m(0, 1).l(0.2, 0).l(0.4, 0.7).l(0.6, 0).l(0.8, 1)});
    G('X', 0.6, {P().m(0, 0).l(0.6, 1), P().m(0, 1).l(0.6, 0)});
    G('Y', 0.6, {P().m(0, 1).l(0.3, 0.5).l(0.6, 1), P().m(0.3, 0.5).l(0.3, 0)});
    G('Z', 0.6, {P().m(0, 1).l(0.6, 1).l(0, 0).l(0.6, 0)});
    G('i', 0.0, {P().m(0, 0).l(0, 0.62), P().m(0, 0.9)});
    f[' '] = Glyph{0.4, {}};
    return f;
}

struct Interval {
    double l, r;
};

// Intersects {x : lo <= a*x + b <= hi} with [l, r].
bool clip_linear(double a, double b, double lo, double hi, double& l, double& r) {
    if (std::abs(a) < 1e-15) return b >= lo && b <= hi;
    double x0 = (lo - b) / a, x1 = (hi - b) / a;
    if (x0 > x1) std::swap(x0, x1);
    l = std::max(l, x0);
    r = std::min(r, x1);
    return l < r;
}

// The chord of the capsule (segment a-b, radius r) on the line y = c; false if none.
bool capsule_chord(const P2& a, const P2& b, double rad, double c, Interval& out) {
    double lo = 1e300, hi = -1e300;
    for (const P2* p : {&a, &b}) {
        double dy = c - p->y;
        if (std::abs(dy) < rad) {
            double h = std::sqrt(rad * rad - dy * dy);
            lo = std::min(lo, p->x - h);
            hi = std::max(hi, p->x + h);
        }
    }
    double ex = b.x - a.x, ey = b.y - a.y, len = std::hypot(ex, ey);
    if (len > 0) {
        double dx = ex / len, dyy = ey / len;
        double l = -1e300, r = 1e300;
        // along: 0 <= (x - a.x) dx + (c - a.y) dy <= len; across: |-(x - a.x) dy + (c - a.y) dx| <= rad
        if (clip_linear(dx, -a.x * dx + (c - a.y) * dyy, 0, len, l, r) &&
            clip_linear(-dyy, a.x * dyy + (c - a.y) * dx, -rad, rad, l, r)) {
            lo = std::min(lo, l);
            hi = std::max(hi, r);
        }
    }
    if (!(lo < hi)) return false;
    out = {lo, hi};
    return true;
}

struct Segment {
    P2 a, b;
    double ylo, yhi;
};

std::vector<Interval> chords(const std::vector<Segment>& segs, double rad, double c) {
    std::vector<Interval> iv;
    Interval t;
    for (auto& s : segs)
        if (c > s.ylo && c < s.yhi && capsule_chord(s.a, s.b, rad, c, t)) iv.push_back(t);
    std::sort(iv.begin(), iv.end(), [](auto& p, auto& q) { return p.l < q.l; });
    std::vector<Interval> merged;
    for (auto& i : iv) {
        if (!merged.empty() && i.l <= merged.back().r)
            merged.back().r = std::max(merged.back().r, i.r);
        else
            merged.push_back(i);
    }
    return merged;
}

bool overlaps(const Interval& p, const Interval& q) { return std::max(p.l, q.l) < std::min(p.r, q.r); }

// A run of trapezoids of one connected piece, kept while its sides stay straight within tol.
struct Run {
    double y0, l0, r0, y1, l1, r1;
    std::vector<std::array<double, 3>> inner;  // (y, l, r) of the boundaries merged away
    bool extends_to(double y, double l, double r, double tol) const {
        for (auto& p : inner) {
            double s = (p[0] - y0) / (y - y0);
            if (std::abs(l0 + s * (l - l0) - p[1]) > tol || std::abs(r0 + s * (r - r0) - p[2]) > tol) return false;
        }
        double s = (y1 - y0) / (y - y0);
        return std::abs(l0 + s * (l - l0) - l1) <= tol && std::abs(r0 + s * (r - r0) - r1) <= tol;
    }
    Trapezoid trapezoid() const { return {y0, y1, l0, r0, l1, r1}; }
};

}  // namespace

const Glyph* find_glyph(char c) {
    static const std::map<char, Glyph> font = make_font();
    auto it = font.find(c);
    return it == font.end() ? nullptr : &it->second;
}

FillStep fill_step(double height, double stroke_width) {
    double dy = std::min(height / 400.0, stroke_width / 16.0);
    return {dy, 0.05 * dy};
}

std::string supported_characters() { return "A-Z, 0-9, i and space"; }

std::vector<Trapezoid> fill_strokes(const std::vector<std::vector<P2>>& strokes, double radius, double dy, double tol) {
    if (!(radius > 0) || !(dy > 0)) throw Error("fill_strokes: radius and dy must be positive");
    std::vector<Segment> segs;
    double ymin = 1e300, ymax = -1e300;
    for (auto& s : strokes) {
        for (std::size_t k = 0; k < s.size(); ++k) {
            const P2& a = s[k];
            const P2& b = s.size() == 1 ? s[k] : s[k + 1];
            if (s.size() > 1 && k + 1 == s.size()) break;
            segs.push_back({a, b, std::min(a.y, b.y) - radius, std::max(a.y, b.y) + radius});
            ymin = std::min(ymin, segs.back().ylo);
            ymax = std::max(ymax, segs.back().yhi);
        }
    }
    std::vector<Trapezoid> out;
    if (segs.empty()) return out;
    auto n = static_cast<std::size_t>(std::ceil((ymax - ymin) / dy));
    double h = (ymax - ymin) / n;
    std::vector<Run> open;  // runs ending at the last emitted line, one per piece
    auto flush = [&]() {
        for (auto& r : open) out.push_back(r.trapezoid());
        open.clear();
    };
    auto emit_trapezoids = [&](double y0, const std::vector<Interval>& below, double y1,
                               const std::vector<Interval>& above) {
        if (open.size() != below.size()) flush();
        if (open.empty()) {
            for (std::size_t j = 0; j < below.size(); ++j)
                open.push_back({y0, below[j].l, below[j].r, y1, above[j].l, above[j].r, {}});
            return;
        }
        for (std::size_t j = 0; j < below.size(); ++j) {
            Run& r = open[j];
            if (r.extends_to(y1, above[j].l, above[j].r, tol)) {
                r.inner.push_back({r.y1, r.l1, r.r1});
                r.y1 = y1;
                r.l1 = above[j].l;
                r.r1 = above[j].r;
            } else {
                out.push_back(r.trapezoid());
                r = {y0, below[j].l, below[j].r, y1, above[j].l, above[j].r, {}};
            }
        }
    };
    // A band becomes one trapezoid per piece when the pieces match across it and its middle
    // line agrees with the trapezoid within tol; otherwise it is halved (a horizontal edge or a
    // split inside the band), down to a sixty-fourth of dy, where the middle line's rectangles fill it.
    std::function<void(double, const std::vector<Interval>&, double, const std::vector<Interval>&, int)> band =
        [&](double y0, const std::vector<Interval>& below, double y1, const std::vector<Interval>& above, int depth) {
            double ym = 0.5 * (y0 + y1);
            std::vector<Interval> mid = chords(segs, radius, ym);
            bool ok = below.size() == mid.size() && mid.size() == above.size();
            for (std::size_t j = 0; ok && j < mid.size(); ++j)
                ok = overlaps(below[j], mid[j]) && overlaps(mid[j], above[j]) &&
                     std::abs(mid[j].l - 0.5 * (below[j].l + above[j].l)) <= tol &&
                     std::abs(mid[j].r - 0.5 * (below[j].r + above[j].r)) <= tol;
            if (ok) {
                if (!mid.empty())
                    emit_trapezoids(y0, below, y1, above);
                else
                    flush();
            } else if (depth < 6) {
                band(y0, below, ym, mid, depth + 1);
                band(ym, mid, y1, above, depth + 1);
            } else {
                flush();
                for (auto& m : mid) out.push_back({y0, y1, m.l, m.r, m.l, m.r});
            }
        };
    std::vector<Interval> below = chords(segs, radius, ymin);
    for (std::size_t k = 0; k < n; ++k) {
        double y0 = ymin + k * h, y1 = k + 1 == n ? ymax : ymin + (k + 1) * h;
        std::vector<Interval> above = chords(segs, radius, y1);
        band(y0, below, y1, above, 0);
        below = std::move(above);
    }
    flush();
    return out;
}

}  // namespace nlos::scenes
