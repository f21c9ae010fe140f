#include "core/capture_arrays.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <numeric>
#include <type_traits>

#include "core/error.h"
#include "core/memory.h"

namespace nlos {

std::string ArrayOptions::name(const std::string& key) const {
    if (!cli_names) return key;
    std::string f = "--" + key;
    for (char& ch : f)
        if (ch == '_') ch = '-';
    return f;
}

std::vector<int> parse_point_columns(const std::string& text, const std::string& where) {
    std::vector<int> cols;
    for (char ch : text) {
        if (ch == ',' || ch == ' ') continue;
        if (ch == 'x' || ch == 'X')
            cols.push_back(0);
        else if (ch == 'y' || ch == 'Y')
            cols.push_back(1);
        else if (ch == 'z' || ch == 'Z')
            cols.push_back(2);
        else
            throw InputError(where, "'" + text + "' is not an order of the columns x, y, z (such as z,x,y)");
    }
    std::vector<int> sorted = cols;
    std::sort(sorted.begin(), sorted.end());
    if (sorted != std::vector<int>{0, 1, 2})
        throw InputError(where, "'" + text + "' must name each of x, y, z once (such as z,x,y)");
    return cols;
}

namespace {

std::string dims_text(const std::vector<std::size_t>& d) {
    if (d.empty()) return "a scalar";
    std::string s;
    for (std::size_t i = 0; i < d.size(); ++i) s += (i ? " x " : "") + std::to_string(d[i]);
    return s;
}

std::size_t product(const std::vector<std::size_t>& d) {
    std::size_t n = 1;
    for (std::size_t x : d) n *= x;
    return n;
}

// The points of a point or normal argument, in the array's (C) order.
struct PointSet {
    enum Kind { Single, List, Grid } kind = Single;
    std::vector<std::size_t> dims;  // {1}, {N} or {X, Y}
    std::vector<Vec3> p;
    std::size_t size() const { return p.size(); }
};

// `scaled`: point arrays (point_scale and point_columns apply); normals are taken as x, y, z.
PointSet read_points(const ArrayArg& a, const ArrayOptions& opt, bool scaled) {
    const std::vector<std::size_t>& s = a.array.shape;
    if (s.empty() || s.back() != 3) {
        std::string hint = !s.empty() && s[0] == 3 && s.size() > 1 ? " (an array of 3 x N needs transposing)" : "";
        throw InputError(a.where,
                         "must hold 3-vectors x, y, z along its last axis; its shape is " + dims_text(s) + hint);
    }
    if (s.size() > 3)
        throw InputError(a.where,
                         "must be one point (3), a list (N x 3) or a grid (X x Y x 3); its shape is " + dims_text(s));
    for (std::size_t d : s)
        if (d == 0) throw InputError(a.where, "is empty (shape " + dims_text(s) + ")");
    PointSet ps;
    if (s.size() == 1 || (s.size() == 2 && s[0] == 1)) {
        ps.kind = PointSet::Single;
        ps.dims = {1};
    } else if (s.size() == 2) {
        ps.kind = PointSet::List;
        ps.dims = {s[0]};
    } else {
        ps.kind = PointSet::Grid;
        ps.dims = {s[0], s[1]};
    }
    const std::vector<double> v = a.array.to_double();
    ps.p.resize(v.size() / 3);
    for (std::size_t i = 0; i < ps.p.size(); ++i) {
        double c[3] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]}, xyz[3] = {c[0], c[1], c[2]};
        if (scaled) {
            for (int k = 0; k < 3; ++k)
                c[k] *= opt.point_scale.empty() ? 1.0 : opt.point_scale[opt.point_scale.size() == 1 ? 0 : k];
            for (int k = 0; k < 3; ++k) xyz[opt.point_columns.empty() ? k : opt.point_columns[k]] = c[k];
        }
        const Vec3 q(xyz[0], xyz[1], xyz[2]);
        if (!is_finite(q)) throw InputError(a.where, "contains NaN or Inf (point " + std::to_string(i) + ")");
        ps.p[i] = q;
    }
    return ps;
}

Vec3 read_vec3(const ArrayArg& a) {
    if (a.array.size() != 3)
        throw InputError(a.where, "must be one position x, y, z (3 values); its shape is " + dims_text(a.array.shape));
    std::vector<double> v = a.array.to_double();
    Vec3 p(v[0], v[1], v[2]);
    if (!is_finite(p)) throw InputError(a.where, "contains NaN or Inf");
    return p;
}

// np.allclose(a, b) with its default tolerances, as Capture::is_confocal.
bool all_close(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        for (int k = 0; k < 3; ++k)
            if (std::abs(a[i][k] - b[i][k]) > 1e-8 + 1e-5 * std::abs(b[i][k])) return false;
    return true;
}

// Eigen-decomposition of a symmetric 3 x 3 matrix by Jacobi rotations: eigenvalues w (ascending)
// and their unit eigenvectors as the columns of V.
void symmetric_eigen(double A[3][3], double w[3], Vec3 vec[3]) {
    double V[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int sweep = 0; sweep < 64; ++sweep) {
        double off = std::abs(A[0][1]) + std::abs(A[0][2]) + std::abs(A[1][2]);
        if (off < 1e-300) break;
        for (int p = 0; p < 2; ++p)
            for (int q = p + 1; q < 3; ++q) {
                if (std::abs(A[p][q]) < 1e-300) continue;
                const double theta = (A[q][q] - A[p][p]) / (2 * A[p][q]);
                const double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1));
                const double c = 1 / std::sqrt(t * t + 1), s = t * c;
                for (int k = 0; k < 3; ++k) {  // A <- A J
                    const double akp = A[k][p], akq = A[k][q];
                    A[k][p] = c * akp - s * akq;
                    A[k][q] = s * akp + c * akq;
                }
                for (int k = 0; k < 3; ++k) {  // A <- J^T A
                    const double apk = A[p][k], aqk = A[q][k];
                    A[p][k] = c * apk - s * aqk;
                    A[q][k] = s * apk + c * aqk;
                }
                for (int k = 0; k < 3; ++k) {
                    const double vkp = V[k][p], vkq = V[k][q];
                    V[k][p] = c * vkp - s * vkq;
                    V[k][q] = s * vkp + c * vkq;
                }
            }
    }
    int order[3] = {0, 1, 2};
    std::sort(order, order + 3, [&](int a, int b) { return A[a][a] < A[b][b]; });
    for (int i = 0; i < 3; ++i) {
        w[i] = A[order[i]][order[i]];
        vec[i] = Vec3(V[0][order[i]], V[1][order[i]], V[2][order[i]]);
    }
}

// The unit normal of the least-squares plane through the points, toward +z (a plane containing the
// z axis toward +x, then +y); (0, 0, 1) when the points determine no plane.
Vec3 fitted_normal(const std::vector<const std::vector<Vec3>*>& sets) {
    Vec3 mean;
    std::size_t n = 0;
    for (auto* s : sets)
        for (const Vec3& p : *s) mean += p, ++n;
    if (n < 3) return {0, 0, 1};
    mean = mean / static_cast<double>(n);
    double A[3][3] = {};
    for (auto* s : sets)
        for (const Vec3& p : *s) {
            Vec3 d = p - mean;
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) A[i][j] += d[i] * d[j];
        }
    double w[3];
    Vec3 v[3];
    symmetric_eigen(A, w, v);
    // No plane: the points span at most a line (the middle spread vanishes against the largest).
    if (!(w[2] > 0) || w[1] <= 1e-12 * w[2]) return {0, 0, 1};
    Vec3 nrm = normalize(v[0]);
    const double eps = 1e-9;
    double sign = std::abs(nrm.z) > eps ? nrm.z : std::abs(nrm.x) > eps ? nrm.x : nrm.y;
    return sign < 0 ? -nrm : nrm;
}

// The grid reordering of orient_grid: new point (i, j) of the reoriented (X', Y') grid is old
// point perm[i * Y' + j] of the (X, Y) grid.
struct GridOrientation {
    bool transposed = false, reverse_first = false, reverse_second = false;
    std::vector<std::size_t> dims;  // X', Y'
    std::vector<std::size_t> perm;
};

GridOrientation orient(const std::vector<Vec3>& p, const std::vector<Vec3>& normals, std::size_t nx, std::size_t ny) {
    Vec3 n;
    for (const Vec3& q : normals) n += q;
    n = length(n) > 0 ? normalize(n) : Vec3(0, 0, 1);
    // The targets: world x projected onto the wall (y when the wall faces x), and n x u.
    Vec3 u = Vec3(1, 0, 0) - n * n.x;
    if (length(u) < 1e-6) u = Vec3(0, 1, 0) - n * n.y;
    u = normalize(u);
    const Vec3 v = cross(n, u);
    const Vec3 a = nx > 1 ? p[(nx - 1) * ny] - p[0] : Vec3();  // along the first axis
    const Vec3 b = ny > 1 ? p[ny - 1] - p[0] : Vec3();         // along the second axis
    GridOrientation g;
    g.transposed = std::abs(dot(b, u)) + std::abs(dot(a, v)) > std::abs(dot(a, u)) + std::abs(dot(b, v));
    const Vec3 first = g.transposed ? b : a, second = g.transposed ? a : b;
    g.reverse_first = dot(first, u) < 0;
    g.reverse_second = dot(second, v) < 0;
    const std::size_t X = g.transposed ? ny : nx, Y = g.transposed ? nx : ny;
    g.dims = {X, Y};
    g.perm.resize(X * Y);
    for (std::size_t i = 0; i < X; ++i)
        for (std::size_t j = 0; j < Y; ++j) {
            const std::size_t i2 = g.reverse_first ? X - 1 - i : i, j2 = g.reverse_second ? Y - 1 - j : j;
            g.perm[i * Y + j] = g.transposed ? j2 * ny + i2 : i2 * ny + j2;
        }
    return g;
}

template <class T>
std::vector<T> permuted(const std::vector<T>& v, const std::vector<std::size_t>& perm) {
    if (v.size() != perm.size()) return v;  // one point (a single laser): nothing to reorder
    std::vector<T> out(v.size());
    for (std::size_t i = 0; i < perm.size(); ++i) out[i] = v[perm[i]];
    return out;
}

}  // namespace

Capture capture_from_arrays(const CaptureArrays& in, const ArrayOptions& opt, const std::string& where) {
    // ---- H's axes
    const std::vector<std::size_t>& hs = in.H.array.shape;
    if (hs.size() < 2)
        throw InputError(in.H.where, "needs a time axis and at least one point axis; its shape is " + dims_text(hs));
    for (std::size_t d : hs)
        if (d == 0) throw InputError(in.H.where, "is empty (shape " + dims_text(hs) + ")");
    const int rank = static_cast<int>(hs.size());
    if (opt.time_axis < -rank || opt.time_axis >= rank)
        throw InputError(opt.name("time_axis"), "must be an axis of H, from " + std::to_string(-rank) + " to " +
                                                    std::to_string(rank - 1) + "; got " +
                                                    std::to_string(opt.time_axis));
    const std::size_t ta = static_cast<std::size_t>(opt.time_axis < 0 ? opt.time_axis + rank : opt.time_axis);
    const std::size_t nt_raw = hs[ta];
    std::vector<std::size_t> point_dims;
    for (std::size_t k = 0; k < hs.size(); ++k)
        if (k != ta) point_dims.push_back(hs[k]);
    const std::size_t np_raw = product(point_dims);
    {
        bool finite = true;
        visit_elements(in.H.array, [&](auto* p) {
            using T = std::remove_const_t<std::remove_pointer_t<decltype(p)>>;
            if constexpr (std::is_floating_point_v<T>) {
                const std::size_t n = in.H.array.size();
                for (std::size_t i = 0; i < n && finite; ++i) finite = std::isfinite(p[i]);
            }
        });
        if (!finite) throw InputError(in.H.where, "contains NaN or Inf");
    }
    if (!std::isfinite(in.delta_t) || in.delta_t <= 0)
        throw InputError(opt.name("delta_t"), "must be a positive bin width in metres of optical path");
    if (!std::isfinite(in.t_start)) throw InputError(opt.name("t_start"), "must be finite");
    if (!in.scene_info.is_object()) throw InputError(opt.name("scene_info"), "must be a dictionary");

    // ---- Rows: first_rows and grid act on a list of histograms (one point axis).
    const bool gridded = opt.grid_nx > 0 || opt.grid_ny > 0;
    if (opt.serpentine && !gridded)
        throw InputError(opt.name("serpentine"), "needs " + opt.name("grid") + " (the scan's rows)");
    if ((opt.first_rows > 0 || gridded) && point_dims.size() != 1)
        throw InputError(
            opt.name(opt.first_rows > 0 ? "first_rows" : "grid"),
            "applies to a list of histograms (H with one point axis); H's point axes are " + dims_text(point_dims));
    if (opt.first_rows > np_raw)
        throw InputError(opt.name("first_rows"),
                         std::to_string(opt.first_rows) + " rows asked, H holds " + std::to_string(np_raw));
    const std::size_t rows = opt.first_rows > 0 ? opt.first_rows : np_raw;
    std::vector<std::size_t> D = point_dims;  // the capture's point axes
    if (opt.first_rows > 0) D = {rows};
    if (gridded) {
        if (opt.grid_nx == 0 || opt.grid_ny == 0 || opt.grid_nx * opt.grid_ny != rows)
            throw InputError(opt.name("grid"), std::to_string(opt.grid_nx) + " x " + std::to_string(opt.grid_ny) +
                                                   " points asked, H holds " + std::to_string(rows) + " histograms" +
                                                   (opt.first_rows ? " (after first rows)" : ""));
        D = {opt.grid_nx, opt.grid_ny};
    }
    // rowmap[q]: the histogram (index over H's point axes, C order) of the capture's point q.
    std::vector<std::size_t> rowmap(product(D));
    for (std::size_t q = 0; q < rowmap.size(); ++q) {
        if (!gridded) {
            rowmap[q] = q;
            continue;
        }
        const std::size_t ix = q / opt.grid_ny, iy = q % opt.grid_ny;
        rowmap[q] = ix * opt.grid_ny + (opt.serpentine && ix % 2 ? opt.grid_ny - 1 - iy : iy);
    }

    // ---- Points and the format.
    if (!opt.point_scale.empty()) {
        if (opt.point_scale.size() != 1 && opt.point_scale.size() != 3)
            throw InputError(opt.name("point_scale"), "needs one number or three (one per column)");
        for (double s : opt.point_scale)
            if (!std::isfinite(s) || s == 0) throw InputError(opt.name("point_scale"), "must be finite and non-zero");
    }
    if (!opt.point_columns.empty()) {
        std::vector<int> sorted = opt.point_columns;
        std::sort(sorted.begin(), sorted.end());
        if (sorted != std::vector<int>{0, 1, 2})
            throw InputError(opt.name("point_columns"), "must name each of x, y, z once");
    }
    const PointSet S = read_points(in.sensor_points, opt, true);
    std::optional<PointSet> L;
    if (in.laser_points) L = read_points(*in.laser_points, opt, true);
    // A list of histograms with grid-shaped points: the grid, in H's (C) order.
    if (D.size() == 1 && !gridded) {
        for (const PointSet* ps : std::initializer_list<const PointSet*>{&S, L ? &*L : nullptr})
            if (ps && ps->kind == PointSet::Grid && product(ps->dims) == D[0]) {
                D = ps->dims;
                break;
            }
    }
    const std::size_t np = product(D);
    // One value per capture point for a point (or normal) set, or false when it does not match H's
    // point axes: a grid of D's shape (grid order), or a list of H's rows (all of them, or the kept ones).
    auto per_point = [&](const PointSet& ps, std::vector<Vec3>& out) {
        if (ps.kind == PointSet::Grid) {
            if (ps.dims != D) return false;
            out = ps.p;
            return true;
        }
        if (ps.kind == PointSet::List && (ps.size() == np_raw || ps.size() == rows) && (np > 1 || ps.size() == 1)) {
            out.resize(np);
            for (std::size_t q = 0; q < np; ++q) out[q] = ps.p[rowmap[q]];
            return true;
        }
        if (ps.kind == PointSet::Single && np == 1) {
            out = ps.p;
            return true;
        }
        return false;
    };

    enum class Kind { Confocal, SingleLaser, PairedConstantSensor, Paired, Exhaustive } kind;
    std::vector<Vec3> sp, lp;  // sensor and laser points of the capture
    bool exhaustive_grids = false;
    if (!L) {
        if (!per_point(S, sp))
            throw InputError(in.sensor_points.where, "its shape " + dims_text(in.sensor_points.array.shape) +
                                                         " does not match H's point axes (" + dims_text(D) +
                                                         "): a confocal capture needs one sensor point per histogram");
        kind = Kind::Confocal;
        lp = sp;
    } else if (L->kind == PointSet::Single && np > 1 && per_point(S, sp)) {
        kind = Kind::SingleLaser;
        lp = L->p;
    } else if (S.kind == PointSet::Single && np > 1 && per_point(*L, lp)) {
        kind = Kind::PairedConstantSensor;
        sp.assign(np, S.p[0]);
    } else if (per_point(S, sp) && per_point(*L, lp)) {
        kind = all_close(sp, lp) ? Kind::Confocal : Kind::Paired;
        if (kind == Kind::Confocal) lp = sp;
    } else {
        // Exhaustive: H's point axes are the laser array's axes, then the sensor array's.
        std::vector<std::size_t> both = L->dims;
        both.insert(both.end(), S.dims.begin(), S.dims.end());
        if (point_dims != both || opt.first_rows > 0 || gridded) {
            std::string what =
                "its point axes (" + dims_text(D) +
                (gridded || opt.first_rows ? ", after " + opt.name(gridded ? "grid" : "first_rows") : "") +
                ") match neither " + in.sensor_points.where + " (" + dims_text(in.sensor_points.array.shape) +
                ") and " + in.laser_points->where + " (" + dims_text(in.laser_points->array.shape) +
                ") as one point each per histogram (confocal, single laser, paired), nor the laser "
                "axes followed by the sensor axes (exhaustive)";
            throw InputError(in.H.where, what);
        }
        kind = Kind::Exhaustive;
        sp = S.p;
        lp = L->p;
        exhaustive_grids = S.kind == PointSet::Grid && L->kind == PointSet::Grid;
    }

    // ---- Normals.
    std::vector<const std::vector<Vec3>*> all_points = {&S.p};
    if (L) all_points.push_back(&L->p);
    const Vec3 fitted = fitted_normal(all_points);
    auto normals_of = [&](const std::optional<ArrayArg>& arg, const PointSet* own, const std::vector<Vec3>& pts,
                          const char* which) {
        if (!arg) return std::vector<Vec3>(pts.size(), fitted);
        PointSet ns = read_points(*arg, opt, false);
        std::vector<Vec3> out;
        if (ns.kind == PointSet::Single) {
            out.assign(pts.size(), ns.p[0]);
        } else if (kind == Kind::Exhaustive || (own && own->kind == PointSet::Single)) {
            if (!own || ns.dims != own->dims || ns.size() != pts.size())
                throw InputError(arg->where, "its shape " + dims_text(arg->array.shape) +
                                                 " is neither one normal nor one per " + which + " point");
            out = ns.p;
        } else if (!per_point(ns, out)) {
            throw InputError(arg->where, "its shape " + dims_text(arg->array.shape) +
                                             " is neither one normal nor one per " + which +
                                             " point (H's point axes: " + dims_text(D) + ")");
        }
        for (Vec3& n : out) {
            if (!(length(n) > 0)) throw InputError(arg->where, "holds a zero-length normal");
            n = normalize(n);
        }
        return out;
    };
    std::vector<Vec3> sn = normals_of(in.sensor_normals, &S, sp, "sensor");
    std::vector<Vec3> ln;
    if (kind == Kind::Confocal && !in.laser_normals)
        ln = sn;
    else
        ln = normals_of(in.laser_normals, L ? &*L : nullptr, lp, "laser");

    // ---- Shifts, per capture point in the order of `rowmap` (before orient_grid).
    std::vector<long long> shift;
    if (!opt.shift_bins.empty()) {
        const std::size_t nh = kind == Kind::Exhaustive ? np_raw : np;
        std::vector<double> sum(nh, 0.0);
        for (const ArrayArg& a : opt.shift_bins) {
            const std::size_t n = a.array.size();
            if (n == 0) throw InputError(a.where, "is empty");
            const std::vector<double> v = a.array.to_double();
            for (double x : v)
                if (!std::isfinite(x)) throw InputError(a.where, "contains NaN or Inf");
            const bool grid_shaped = kind != Kind::Exhaustive && D.size() == 2 && a.array.shape == D;
            for (std::size_t q = 0; q < nh; ++q) {
                if (n == 1)
                    sum[q] += v[0];
                else if (grid_shaped)
                    sum[q] += v[q];
                else if (kind == Kind::Exhaustive ? n == nh : (n == np_raw || n == rows))
                    sum[q] += v[kind == Kind::Exhaustive ? q : rowmap[q]];
                else
                    throw InputError(a.where, "its shape " + dims_text(a.array.shape) +
                                                  " holds neither one shift nor one per histogram (" +
                                                  std::to_string(nh) + (D.size() == 2 ? ", or " + dims_text(D) : "") +
                                                  ")");
            }
        }
        shift.resize(nh);
        const double k = static_cast<double>(opt.shift_bins.size());
        for (std::size_t q = 0; q < nh; ++q) {
            const double s = std::round(sum[q] / k);  // half away from zero, as MATLAB's round
            if (std::abs(s) > 1e15) throw InputError(opt.shift_bins[0].where, "holds an absurd shift");
            shift[q] = static_cast<long long>(s);
        }
    }

    // ---- orient_grid: reorder the grid(s) and, with them, which histogram each point reads.
    std::vector<std::size_t> src(kind == Kind::Exhaustive ? np_raw : np);  // H's histogram of each capture point
    for (std::size_t q = 0; q < src.size(); ++q) src[q] = kind == Kind::Exhaustive ? q : rowmap[q];
    std::vector<std::size_t> out_dims = kind == Kind::Exhaustive ? point_dims : D;
    nlohmann::json oriented = nullptr;
    if (opt.orient_grid) {
        auto record = [](const GridOrientation& g) {
            return nlohmann::json{{"transposed", g.transposed}, {"reversed", {g.reverse_first, g.reverse_second}}};
        };
        if (kind != Kind::Exhaustive) {
            if (D.size() != 2)
                throw InputError(opt.name("orient_grid"), "needs a grid of points (X x Y x 3, or " + opt.name("grid") +
                                                              "); the capture's points are a list of " +
                                                              std::to_string(np));
            // The grid's geometry: the sensor points, or the laser points when the sensor is one point.
            const bool by_laser = kind == Kind::PairedConstantSensor;
            GridOrientation g = orient(by_laser ? lp : sp, by_laser ? ln : sn, D[0], D[1]);
            sp = permuted(sp, g.perm);
            sn = permuted(sn, g.perm);
            lp = permuted(lp, g.perm);
            ln = permuted(ln, g.perm);
            src = permuted(src, g.perm);
            if (!shift.empty()) shift = permuted(shift, g.perm);
            D = g.dims;
            out_dims = D;
            oriented = record(g);
        } else {
            if (!exhaustive_grids)
                throw InputError(opt.name("orient_grid"),
                                 "needs grids of points (X x Y x 3) for both lasers and sensors");
            GridOrientation gl = orient(lp, ln, L->dims[0], L->dims[1]);
            GridOrientation gs = orient(sp, sn, S.dims[0], S.dims[1]);
            lp = permuted(lp, gl.perm);
            ln = permuted(ln, gl.perm);
            sp = permuted(sp, gs.perm);
            sn = permuted(sn, gs.perm);
            const std::size_t ns = sp.size();
            std::vector<std::size_t> s2(src.size());
            for (std::size_t l = 0; l < lp.size(); ++l)
                for (std::size_t s = 0; s < ns; ++s) s2[l * ns + s] = gl.perm[l] * ns + gs.perm[s];
            src = s2;
            if (!shift.empty()) shift = permuted(shift, s2);
            out_dims = {gl.dims[0], gl.dims[1], gs.dims[0], gs.dims[1]};
            oriented = {{"laser", record(gl)}, {"sensor", record(gs)}};
        }
    }

    // ---- Time: shift, downsample, max_bins, skip_bins.
    if (opt.downsample_t < 1) throw InputError(opt.name("downsample_t"), "must be at least 1");
    std::size_t nt = nt_raw / opt.downsample_t;
    if (nt == 0)
        throw InputError(opt.name("downsample_t"), "leaves no bins: H has " + std::to_string(nt_raw) +
                                                       " bins, fewer than " + std::to_string(opt.downsample_t));
    if (opt.max_bins > 0) nt = std::min(nt, opt.max_bins);
    if (opt.skip_bins >= nt)
        throw InputError(opt.name("skip_bins"), std::to_string(opt.skip_bins) + " bins zeroed of " +
                                                    std::to_string(nt) + ": nothing would be left");
    const std::size_t npts = src.size();
    check_fits_in_memory(4.0 * static_cast<double>(nt) * static_cast<double>(npts), in.H.where, "the capture");
    Capture c;
    c.H.assign(nt * npts, 0.0f);
    // Element (t, histogram h) of H as given: the time axis has stride `st` (the points after it).
    std::size_t st = 1;
    for (std::size_t k = ta + 1; k < hs.size(); ++k) st *= hs[k];
    const std::size_t ds = opt.downsample_t;
    visit_elements(in.H.array, [&](auto* p) {
        for (std::size_t q = 0; q < npts; ++q) {
            const std::size_t h = src[q];
            const std::size_t base = (h / st) * nt_raw * st + h % st;
            const long long sh = shift.empty() ? 0 : shift[q];
            for (std::size_t j = opt.skip_bins; j < nt; ++j) {
                double acc = 0;
                for (std::size_t d = 0; d < ds; ++d) {
                    const long long t = static_cast<long long>(j * ds + d) + sh;
                    if (t >= 0 && t < static_cast<long long>(nt_raw))
                        acc += static_cast<double>(p[base + static_cast<std::size_t>(t) * st]);
                }
                c.H[j * npts + q] = static_cast<float>(acc);
            }
        }
    });

    // ---- The capture. Points, normals and positions at the float32 precision the tal file stores
    // them in, so that the capture in memory is the capture its file holds.
    // (Through a volatile float: GCC 12.2's vectoriser at -O2 folds the pair of conversions of
    // adjacent x, y into nothing, leaving only z rounded.)
    auto f32 = [](double x) {
        volatile float f = static_cast<float>(x);
        return static_cast<double>(f);
    };
    auto as_stored = [&](std::vector<Vec3>& v) {
        for (Vec3& p : v) p = Vec3(f32(p.x), f32(p.y), f32(p.z));
    };
    as_stored(sp);
    as_stored(sn);
    as_stored(lp);
    as_stored(ln);
    c.shape = {nt};
    auto list_grid = [](std::vector<Vec3> p, std::vector<Vec3> n) {
        return WallGrid::list(std::move(p), std::move(n));
    };
    auto xy_grid = [](std::vector<Vec3> p, std::vector<Vec3> n, std::size_t x, std::size_t y) {
        WallGrid g;
        g.format = GridFormat::X_Y_3;
        g.dims = {x, y};
        g.xyz = std::move(p);
        g.normals = std::move(n);
        return g;
    };
    if (kind == Kind::Exhaustive) {
        if (exhaustive_grids) {
            c.h_format = HFormat::T_Lx_Ly_Sx_Sy;
            c.laser_grid = xy_grid(lp, ln, out_dims[0], out_dims[1]);
            c.sensor_grid = xy_grid(sp, sn, out_dims[2], out_dims[3]);
            c.shape.insert(c.shape.end(), out_dims.begin(), out_dims.end());
        } else {
            c.h_format = HFormat::T_Li_Si;
            c.laser_grid = list_grid(lp, ln);
            c.sensor_grid = list_grid(sp, sn);
            c.shape.push_back(lp.size());
            c.shape.push_back(sp.size());
        }
    } else {
        if (D.size() > 2)
            throw InputError(in.H.where, "has " + std::to_string(D.size()) + " point axes (" + dims_text(D) +
                                             "); one point each per histogram needs a list (N) or a grid (X x Y)");
        c.h_format = D.size() == 2 ? HFormat::T_Sx_Sy : HFormat::T_Si;
        c.shape.insert(c.shape.end(), D.begin(), D.end());
        c.sensor_grid = D.size() == 2 ? xy_grid(sp, sn, D[0], D[1]) : list_grid(sp, sn);
        if (kind == Kind::SingleLaser)
            c.laser_grid = list_grid(lp, ln);
        else
            c.laser_grid = D.size() == 2 ? xy_grid(lp, ln, D[0], D[1]) : list_grid(lp, ln);
    }
    if (in.sensor_position) c.sensor_xyz = read_vec3(*in.sensor_position);
    if (in.laser_position) c.laser_xyz = read_vec3(*in.laser_position);
    c.sensor_xyz = Vec3(f32(c.sensor_xyz.x), f32(c.sensor_xyz.y), f32(c.sensor_xyz.z));
    c.laser_xyz = Vec3(f32(c.laser_xyz.x), f32(c.laser_xyz.y), f32(c.laser_xyz.z));
    c.delta_t = in.delta_t * static_cast<double>(ds);
    c.t_start = in.t_start - (opt.bin_centred ? in.delta_t / 2 : 0.0);
    c.t_accounts_first_and_last_bounces = in.t_accounts_first_and_last_bounces;
    c.scene_info = in.scene_info;
    // What was done to the arrays, for the record (only what differs from the defaults).
    nlohmann::json done = nlohmann::json::object();
    if (ta != 0) done["time_axis"] = ta;
    if (opt.first_rows) done["first_rows"] = opt.first_rows;
    if (gridded) done["grid"] = {opt.grid_nx, opt.grid_ny};
    if (opt.serpentine) done["serpentine"] = true;
    if (!opt.shift_bins.empty()) done["shift_bins_arrays"] = opt.shift_bins.size();
    if (ds > 1) done["downsample_t"] = ds;
    if (opt.max_bins) done["max_bins"] = opt.max_bins;
    if (opt.skip_bins) done["skip_bins"] = opt.skip_bins;
    if (opt.bin_centred) done["bin_centred"] = true;
    if (!opt.point_scale.empty()) done["point_scale"] = opt.point_scale;
    if (!opt.point_columns.empty()) {
        std::string cols;
        for (int k : opt.point_columns) cols += std::string(cols.empty() ? "" : ",") + "xyz"[k];
        done["point_columns"] = cols;
    }
    if (!oriented.is_null()) done["orient_grid"] = oriented;
    if (!done.empty()) c.scene_info["from_arrays"] = done;
    c.validate(where);
    return c;
}

}  // namespace nlos
