// The `nlos analyze` reports: bad input is an InputError before anything is written, and good
// input writes parseable JSON figures and their pictures.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "analysis/report.h"
#include "core/error.h"
#include "test_files.h"

using namespace nlos;
using namespace nlos::analysis;
namespace fs = std::filesystem;

namespace {
nlohmann::json load(const fs::path& p) {
    std::ifstream f(p);
    return nlohmann::json::parse(f);
}
}  // namespace

TEST_CASE("cone report: bad layouts, points and windows are input errors with no output", "[report]") {
    const test::ScratchDir scratch("analysis_report");
    ConeReportOptions o;
    o.out = scratch / "bad";
    o.layout.grid = {0, 4};
    CHECK_THROWS_AS(run_cone_report(o), InputError);  // no points
    o.layout.grid = {8, 8};
    o.layout.type = "laser";
    o.layout.lasers = {};
    CHECK_THROWS_AS(run_cone_report(o), InputError);  // no laser points
    o.layout.type = "confocal";
    o.point = {0, 0, 0};
    CHECK_THROWS_AS(run_cone_report(o), InputError);  // on the wall
    o.point = {0, 0, 1};
    o.mtf.window = 2.5;
    CHECK_THROWS_AS(run_cone_report(o), InputError);  // window larger than the half-space in front of the wall
    o.layout.type = "spiral";
    CHECK_THROWS_AS(run_cone_report(o), InputError);
    o.out = scratch / "missing_dir/x";
    o.layout.type = "confocal";
    o.mtf.window = 0.25;
    CHECK_THROWS_AS(run_cone_report(o), InputError);  // unwritable output
    for (auto& e : fs::directory_iterator(scratch.path())) CHECK(e.path().filename().string().rfind("bad", 0) != 0);
}

TEST_CASE("cone, walls, psf and wdf reports write their figures", "[report]") {
    const test::ScratchDir scratch("analysis_report");
    const fs::path d = scratch.path();
    ConeReportOptions c;
    c.out = (d / "cone").string();
    c.layout.grid = {11, 11};
    c.numerical = true;
    c.mtf.n = 24;
    c.mtf.window = 0.25;
    c.mtf.nu_c = 15;
    c.azimuths = 8;
    nlohmann::json jc = run_cone_report(c);
    CHECK(fs::exists(d / "cone.json"));
    CHECK(fs::exists(d / "cone_mtf3d.h5"));
    CHECK(load(d / "cone.json")["analytic"]["half_angle_deg"].size() == 8);

    WallsReportOptions w;
    w.out = (d / "walls").string();
    w.theta_deg = {60, 120, 150};
    w.sensors = 5;
    w.bins = 100;
    w.delta_t = 0.04;
    nlohmann::json jw = run_walls_report(w);
    // The comparison of 120 and 150 deg: identical counts and support.
    bool found = false;
    for (auto& cmp : jw["comparisons"])
        if (cmp["theta_deg"][0] == 120.0 && cmp["theta_deg"][1] == 150.0) {
            found = true;
            CHECK(cmp["counts_identical"].get<bool>());
            CHECK(cmp["simulated_support_identical"].get<bool>());
        }
    CHECK(found);

    PsfReportOptions p;
    p.out = (d / "psf").string();
    p.aperture = {0.5, 0.5};
    p.spacing = 0.02;
    p.lambda = 0.08;
    p.depths = {1.0};
    p.offsets = {0.0};
    p.image_n = 16;
    p.image_step = 0.01;
    p.map_depths = 3;
    p.map_offsets = 3;
    nlohmann::json jp = run_psf_report(p);
    CHECK(jp["targets"].size() == 1);
    p.depths = {0.0};
    CHECK_THROWS_AS(run_psf_report(p), InputError);

    WdfReportOptions f;
    f.out = (d / "wdf").string();
    f.n = 64;
    f.z = {0.3};
    nlohmann::json jf = run_wdf_report(f);
    CHECK(jf["distances"].size() == 1);
    f.n = 63;  // odd: the mu axis would sit half a bin off its centre
    CHECK_THROWS_AS(run_wdf_report(f), InputError);
    f.n = 64;
    f.dx = 0.01;  // coarser than lambda / 4
    CHECK_THROWS_AS(run_wdf_report(f), InputError);
}

TEST_CASE("metrics report: missing inputs are input errors", "[report]") {
    MetricsReportOptions m;
    CHECK_THROWS_AS(run_metrics_report(m), InputError);
    m.volume = "/nonexistent/v.h5";
    m.ground_truth = "/nonexistent/gt.json";
    CHECK_THROWS_AS(run_metrics_report(m), InputError);
}
