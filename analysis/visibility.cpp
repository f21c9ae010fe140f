#include "analysis/visibility.h"

#include <algorithm>
#include <cmath>

#include "analysis/window.h"
#include "core/error.h"
#include "core/fft.h"
#include "core/units.h"
#include "recon/method.h"
#include "recon/synthetic.h"

namespace nlos::analysis {

const char* to_string(FeatureKind k) {
    switch (k) {
        case FeatureKind::Patch: return "patch";
        case FeatureKind::Edge: return "edge";
        case FeatureKind::Corner: return "corner";
        case FeatureKind::Gap: return "gap";
        case FeatureKind::Curved: return "curved";
    }
    return "?";
}

FeatureKind feature_from_string(const std::string& s) {
    for (auto k : {FeatureKind::Patch, FeatureKind::Edge, FeatureKind::Corner, FeatureKind::Gap, FeatureKind::Curved})
        if (s == to_string(k)) return k;
    throw InputError("--feature", "unknown feature '" + s + "' (patch, edge, corner, gap, curved)");
}

Vec3 rotate_normal(const Vec3& n0, double psi_deg) {
    double a = psi_deg * kPi / 180, c = std::cos(a), s = std::sin(a);
    return normalize(Vec3(n0.x * c - n0.z * s, n0.y, n0.x * s + n0.z * c));
}

namespace {

struct Frame {
    Vec3 n, t1, t2;
};

Frame feature_frame(const Vec3& n0) {
    Frame f;
    f.n = normalize(n0);
    Vec3 ey(0, 1, 0);
    if (std::abs(dot(ey, f.n)) > 0.99) ey = Vec3(1, 0, 0);
    f.t2 = normalize(ey - f.n * dot(ey, f.n));
    f.t1 = cross(f.t2, f.n);
    return f;
}

// Surface density of the feature at offset d from its centre: a Gaussian sheet of width sigma.
double feature_value(const Feature& f, const Frame& fr, const Vec3& d, double sigma) {
    auto sheet = [&](double h) { return std::exp(-0.5 * h * h / (sigma * sigma)); };
    double hs = 0.5 * f.size;
    double a = dot(d, fr.t1), b = dot(d, fr.t2), h = dot(d, fr.n);
    bool in_b = std::abs(b) <= hs;
    switch (f.kind) {
        case FeatureKind::Patch: return (in_b && std::abs(a) <= hs) ? sheet(h) : 0.0;
        case FeatureKind::Edge: return (in_b && a >= -hs && a <= 0) ? sheet(h) : 0.0;
        case FeatureKind::Gap: return (in_b && std::abs(a) <= hs && std::abs(a) >= 0.5 * f.gap) ? sheet(h) : 0.0;
        case FeatureKind::Corner: {
            double v = (in_b && a >= -hs && a <= 0) ? sheet(h) : 0.0;
            double al = f.angle_deg * kPi / 180;
            Vec3 w = fr.t1 * (-std::cos(al)) + fr.n * (-std::sin(al));  // the second half's direction
            Vec3 n2 = normalize(cross(w, fr.t2));
            double a2 = dot(d, w);
            if (in_b && a2 >= 0 && a2 <= hs) v = std::max(v, sheet(dot(d, n2)));
            return v;
        }
        case FeatureKind::Curved: {
            double R = std::abs(f.radius);
            // Convex toward the wall (radius > 0): the sphere's centre lies behind the surface.
            Vec3 c = f.radius > 0 ? fr.n * -R : fr.n * R;
            Vec3 q = d - c;
            bool front = f.radius > 0 ? dot(q, fr.n) > 0 : dot(q, fr.n) < 0;
            if (!front || !in_b || std::abs(a) > hs) return 0.0;
            return sheet(length(q) - R);
        }
    }
    return 0.0;
}

// Energy of the volume (time-summed for 4D) in the spatial-frequency shell [f_lo, f_hi] after a
// Hann taper, by Parseval on one scale with `total`: sum over the shell of |FFT|^2 / N (N the
// number of voxels), so that summed over every frequency it equals `total`, the tapered box's
// plain sum of squares; `untapered` gets the sum of squares without the taper. Units: (voxel
// value)^2 summed over voxels.
double band_energy(const Volume& v, double f_lo, double f_hi, double& total, double& untapered) {
    std::size_t nx = v.nx(), ny = v.ny(), nz = v.nz(), nvox = v.voxels();
    if (nx < 2 || ny < 2 || nz < 2) throw InputError("volume", "the scored box needs at least 2 voxels per axis");
    FftBuffer buf(nvox);
    auto taper = [](std::size_t i, std::size_t n) { return hann(i, n); };
    total = 0;
    untapered = 0;
    for (std::size_t ix = 0; ix < nx; ++ix)
        for (std::size_t iy = 0; iy < ny; ++iy)
            for (std::size_t iz = 0; iz < nz; ++iz) {
                double s = 0;
                for (std::size_t it = 0; it < v.nt(); ++it) s += v.data[it * nvox + (ix * ny + iy) * nz + iz];
                untapered += s * s;
                float st = float(s * taper(ix, nx) * taper(iy, ny) * taper(iz, nz));
                total += double(st) * double(st);  // what the transform sees
                buf[(ix * ny + iy) * nz + iz] = cfloat(st, 0.f);
            }
    FftPlan plan({int(nx), int(ny), int(nz)}, 1, buf.data(), buf.data(), FFTW_FORWARD);
    plan.execute();
    double dfx = 1 / (nx * (v.x[1] - v.x[0])), dfy = 1 / (ny * (v.y[1] - v.y[0])), dfz = 1 / (nz * (v.z[1] - v.z[0]));
    // Only |f| enters below, so the sign of an even axis's Nyquist bin does not matter.
    auto fr = [](std::size_t i, std::size_t n, double df) { return double(fft_signed_index(i, n)) * df; };
    double e = 0;
    for (std::size_t ix = 0; ix < nx; ++ix)
        for (std::size_t iy = 0; iy < ny; ++iy)
            for (std::size_t iz = 0; iz < nz; ++iz) {
                double r = length(Vec3(fr(ix, nx, dfx), fr(iy, ny, dfy), fr(iz, nz, dfz)));
                if (r >= f_lo && r <= f_hi) e += std::norm(buf[(ix * ny + iy) * nz + iz]);
            }
    return e / double(nvox);  // Parseval: sum |F|^2 = N sum |f|^2 for the unnormalised forward DFT
}

}  // namespace

SpectralVisibility spectral_visibility(const Feature& f, const Layout& layout, const SpectralOptions& o,
                                       SpectrumSlice* slice) {
    validate_layout(layout, "layout");
    validate_point(f.p, "feature point");
    if (!(o.window > 0) || f.p.z <= 0.5 * o.window)
        throw InputError("--window", "window of side " + std::to_string(o.window) +
                                         " m around z = " + std::to_string(f.p.z) + " m reaches the wall");
    if (o.n < 8 || o.n > 256 || o.n % 2) throw InputError("--n", "voxels per side must be even, 8..256");
    if (!(o.nu_lo > 0) || !(o.nu_hi > o.nu_lo)) throw InputError("--band", "need 0 < nu_lo < nu_hi");
    if (!(f.size > 0) || f.size > o.window) throw InputError("--size", "feature size must be in (0, window]");
    ConeAnalysis cone = analytic_cone(f.p, layout, 8);
    std::size_t n = o.n;
    double voxel = o.window / n, df = 1.0 / o.window;
    SpectralVisibility out;
    out.band_f_lo = o.nu_lo * cone.m_min;
    out.band_f_hi = o.nu_hi * cone.m_max;
    if (out.band_f_hi > 0.5 / voxel)
        throw InputError("--band", "band reaches " + std::to_string(out.band_f_hi) +
                                       " cycles/m, beyond the voxel Nyquist " + std::to_string(0.5 / voxel));
    Frame fr = feature_frame(f.n);
    FftBuffer buf(n * n * n);
    fill_windowed_cube(buf, n, voxel, [&](const Vec3& d, double tx, double ty, double tz) {
        return cfloat(float(feature_value(f, fr, d, 0.7 * voxel) * tx * ty * tz), 0.0f);
    });
    int nn = static_cast<int>(n);
    FftPlan plan({nn, nn, nn}, 1, buf.data(), buf.data(), FFTW_FORWARD);
    plan.execute();
    auto freq = [&](std::size_t i) { return double(fft_signed_index(i, n)) * df; };
    double inside = 0, total = 0;
    for (std::size_t ix = 0; ix < n; ++ix)
        for (std::size_t iy = 0; iy < n; ++iy)
            for (std::size_t iz = 0; iz < n; ++iz) {
                Vec3 fq(freq(ix), freq(iy), freq(iz));
                double r = length(fq);
                if (r < out.band_f_lo || r > out.band_f_hi) continue;
                double e = std::norm(buf[(ix * n + iy) * n + iz]);
                total += e;
                if (cone.contains_direction(fq)) inside += e;
            }
    out.fraction = total > 0 ? inside / total : 0;
    if (slice) {
        slice->n = n;
        slice->df = df;
        slice->power.assign(n * n, 0.0f);
        slice->cone.assign(n * n, 0);
        for (std::size_t iz = 0; iz < n; ++iz)
            for (std::size_t ix = 0; ix < n; ++ix) {
                // centred index c = i - n/2 is FFT index (c + n) mod n
                const std::size_t fx = (ix + n / 2) % n, fz = (iz + n / 2) % n;
                slice->power[iz * n + ix] = static_cast<float>(std::norm(buf[(fx * n + 0) * n + fz]));
                const Vec3 fq(freq(fx), 0.0, freq(fz));
                slice->cone[iz * n + ix] = length(fq) > 0 && cone.contains_direction(fq) ? 1 : 0;
            }
    }
    out.normal_visible = cone.contains_direction(f.n);
    out.normal_margin_deg = cone.direction_margin_deg(f.n);
    return out;
}

void finish_curve(AngleCurve& c) {
    c.relative.assign(c.value.size(), 0.0);
    if (c.value.empty() || !(c.value[0] > 0)) return;
    for (std::size_t i = 0; i < c.value.size(); ++i) c.relative[i] = c.value[i] / c.value[0];
    c.psi_half_deg = -1;
    for (std::size_t i = 1; i < c.relative.size(); ++i)
        if (c.relative[i] <= 0.5) {
            double r0 = c.relative[i - 1], r1 = c.relative[i];
            double t = r0 == r1 ? 0 : (r0 - 0.5) / (r0 - r1);
            c.psi_half_deg = c.psi_deg[i - 1] + t * (c.psi_deg[i] - c.psi_deg[i - 1]);
            return;
        }
}

AngleCurve predicted_patch_curve(const Feature& patch, const Layout& layout, const SpectralOptions& o,
                                 const std::vector<double>& psi_deg) {
    if (psi_deg.empty()) throw InputError("--psi", "need at least one rotation angle");
    AngleCurve c;
    for (double psi : psi_deg) {
        Feature f = patch;
        f.n = rotate_normal(patch.n, psi);
        c.psi_deg.push_back(psi);
        c.value.push_back(spectral_visibility(f, layout, o).fraction);
    }
    finish_curve(c);
    return c;
}

AngleCurve recon_patch_curve(const Feature& patch, const ReconVisibilityOptions& o,
                             const std::vector<double>& psi_deg) {
    validate_point(patch.p, "patch point");
    if (psi_deg.empty()) throw InputError("--psi", "need at least one rotation angle");
    if (o.wall_n < 2 || !(o.aperture > 0)) throw InputError("--wall-n", "need a wall grid of at least 2 x 2");
    if (!(o.point_spacing > 0) || !(o.voxel > 0) || !(o.delta_t > 0))
        throw InputError("--voxel", "spacings must be positive");
    const recon::MethodInfo& method = recon::find_method(o.method);
    double box = o.box > 0 ? o.box : 0.75 * patch.size;
    if (patch.p.z <= box) throw InputError("--box", "measurement box reaches the wall");
    AngleCurve c;
    for (double psi : psi_deg) {
        Frame fr = feature_frame(rotate_normal(patch.n, psi));
        std::vector<recon::PointTarget> pts;
        std::size_t m = std::max<std::size_t>(1, static_cast<std::size_t>(std::round(patch.size / o.point_spacing)));
        double step = patch.size / m, area = step * step;
        for (std::size_t i = 0; i < m; ++i)
            for (std::size_t j = 0; j < m; ++j) {
                double a = -0.5 * patch.size + (i + 0.5) * step, b = -0.5 * patch.size + (j + 0.5) * step;
                pts.push_back({patch.p + fr.t1 * a + fr.t2 * b, area});
            }
        double far = 0;
        for (auto& q : pts) far = std::max(far, length(q.position) + 0.75 * o.aperture);
        recon::SynthOptions so;
        so.delta_t = o.delta_t;
        so.pulse_fwhm = o.pulse_fwhm;
        so.bins = o.bins ? o.bins : static_cast<std::size_t>(std::ceil((2 * far + 4 * o.pulse_fwhm) / o.delta_t));
        Capture cap = o.confocal ? recon::synth_confocal(pts, o.wall_n, o.wall_n, o.aperture, so)
                                 : recon::synth_single_laser(pts, o.laser, o.wall_n, o.wall_n, o.aperture, so);
        recon::Params prm;
        prm.method = o.method;
        prm.quiet = true;
        prm.volume.x_min = patch.p.x - box;
        prm.volume.x_max = patch.p.x + box;
        prm.volume.y_min = patch.p.y - box;
        prm.volume.y_max = patch.p.y + box;
        prm.volume.z_min = patch.p.z - box;
        prm.volume.z_max = patch.p.z + box;
        prm.volume.voxel = o.voxel;
        prm.volume.voxel_z = o.voxel;
        Volume v = method.run(cap, prm);
        double total = 0, plain = 0;
        c.value.push_back(box_band_energy(v, patch.p, box, o.f_lo, o.f_hi, total, &plain));
        c.total.push_back(total);
        c.untapered.push_back(plain);
        c.psi_deg.push_back(psi);
    }
    finish_curve(c);
    return c;
}

double box_band_energy(const Volume& v, const Vec3& p, double box, double f_lo, double f_hi, double& total,
                       double* untapered) {
    // A perspective volume's planes have their own lateral axes: take the box at the true positions.
    if (!lateral_scale(v).empty())
        return box_band_energy(wall_frame(v, p.x - box, p.x + box, p.y - box, p.y + box), p, box, f_lo, f_hi, total,
                               untapered);
    auto range = [&](const std::vector<double>& a, double c, std::size_t& lo, std::size_t& hi) {
        lo = a.size();
        hi = 0;
        for (std::size_t i = 0; i < a.size(); ++i)
            if (std::abs(a[i] - c) <= box + 1e-9) {
                lo = std::min(lo, i);
                hi = std::max(hi, i + 1);
            }
        if (hi < lo + 2) throw InputError("--box", "the box around the point holds fewer than 2 voxels along an axis");
    };
    std::size_t x0, x1, y0, y1, z0, z1;
    range(v.x, p.x, x0, x1);
    range(v.y, p.y, y0, y1);
    range(v.z, p.z, z0, z1);
    Volume c;
    c.x.assign(v.x.begin() + x0, v.x.begin() + x1);
    c.y.assign(v.y.begin() + y0, v.y.begin() + y1);
    c.z.assign(v.z.begin() + z0, v.z.begin() + z1);
    c.allocate();
    std::size_t nvox = v.voxels();
    for (std::size_t ix = x0; ix < x1; ++ix)
        for (std::size_t iy = y0; iy < y1; ++iy)
            for (std::size_t iz = z0; iz < z1; ++iz) {
                double s = 0;
                for (std::size_t it = 0; it < v.nt(); ++it) s += v.data[it * nvox + (ix * v.ny() + iy) * v.nz() + iz];
                c.at(ix - x0, iy - y0, iz - z0) = float(s);
            }
    double plain = 0;
    double e = band_energy(c, f_lo, f_hi, total, plain);
    if (untapered) *untapered = plain;
    return e;
}

AngleCurve volume_patch_curve(const std::vector<Volume>& volumes, const std::vector<double>& psi_deg, const Vec3& p,
                              double box, double f_lo, double f_hi) {
    if (volumes.empty() || volumes.size() != psi_deg.size())
        throw InputError("--volumes", "need one volume per rotation angle (--psi)");
    AngleCurve c;
    for (std::size_t i = 0; i < volumes.size(); ++i) {
        double total = 0, plain = 0;
        c.psi_deg.push_back(psi_deg[i]);
        c.value.push_back(box_band_energy(volumes[i], p, box, f_lo, f_hi, total, &plain));
        c.total.push_back(total);
        c.untapered.push_back(plain);
    }
    finish_curve(c);
    return c;
}

}  // namespace nlos::analysis
