// `nlos render` end to end: a run writes a capture tal's schema describes; bad input exits with
// code 2 and a one-line "error: <file>: <field>: ..." on stderr, leaving no output file.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_run.h"
#include "core/capture_io.h"

namespace fs = std::filesystem;

namespace {

std::string dir() {
    static const nlos::test::ScratchDir d("test_cli_render");
    return d.path();
}

// A 0.2 m quad at z = 0.8 facing the wall, buffer in an external .bin.
void write_scene(const std::string& path) {
    float pos[12] = {-0.1f, -0.1f, 0.8f, -0.1f, 0.1f, 0.8f, 0.1f, 0.1f, 0.8f, 0.1f, -0.1f, 0.8f};
    std::uint16_t idx[6] = {0, 1, 2, 0, 2, 3};
    std::ofstream b(dir() + "/quad.bin", std::ios::binary);
    b.write(reinterpret_cast<const char*>(pos), sizeof pos);
    b.write(reinterpret_cast<const char*>(idx), sizeof idx);
    b.close();
    std::ofstream(path) << R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
 "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
 "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1], "metallicFactor": 0}}],
 "buffers": [{"byteLength": 60, "uri": "quad.bin"}],
 "bufferViews": [{"buffer": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 12}],
 "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"},
               {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}]})";
}

using Run = nlos::test::CliRun;

Run run_nlos(const std::string& args) { return nlos::test::run_cli(args, dir()); }

std::string config(const std::string& extra_scan = "", const std::string& time = R"("bins": 96, "bin_width_ps": 32)") {
    return std::string(R"({"scene": "quad.gltf", "scan": {"type": "confocal", "sensor_grid": [4, 4])") + extra_scan +
           R"(}, "time": {)" + time +
           R"(}, "render": {"samples_per_point": 64, "seed": 3, "estimator": "monte-carlo"}, "output": "out.h5"})";
}

void write(const std::string& name, const std::string& text) { std::ofstream(dir() + "/" + name) << text; }

// The closing line is the last on stderr; error runs print exactly one line.
void expect_input_error(const Run& r, const std::string& file, const std::string& field) {
    nlos::test::check_input_error(r, {file, field});
}

}  // namespace

TEST_CASE("nlos render writes a capture", "[cli][render]") {
    write_scene(dir() + "/quad.gltf");
    write("cap.json", config());
    std::string out = dir() + "/out.h5";
    Run ok = run_nlos("render " + dir() + "/cap.json --quiet --threads 2");
    INFO("stderr: " << ok.err);
    REQUIRE(ok.code == 0);
    CHECK(ok.err.find("paths/s") != std::string::npos);
    CHECK(ok.err.find("rays/s") != std::string::npos);
    CHECK(ok.err.find("peak memory") != std::string::npos);
    nlos::Capture c = nlos::read_capture(out);
    CHECK(c.h_format == nlos::HFormat::T_Sx_Sy);
    CHECK(c.shape == std::vector<std::size_t>{96, 4, 4});
    CHECK(c.is_confocal());
    CHECK(c.scene_info.contains("ground_truth"));
    CHECK(c.scene_info["ground_truth"]["depth"].size() == 128);
    CHECK(c.scene_info["config"]["render"]["seed"] == 3);
    // --threads 1 and --seed: same seed, same H, for any thread count.
    Run one = run_nlos("render " + dir() + "/cap.json --quiet --threads 1 -o " + dir() + "/one.h5");
    REQUIRE(one.code == 0);
    nlos::Capture c1 = nlos::read_capture(dir() + "/one.h5");
    CHECK(c1.H == c.H);
    Run seeded = run_nlos("render " + dir() + "/cap.json --quiet --seed 9 -o " + dir() + "/s9.h5");
    REQUIRE(seeded.code == 0);
    CHECK(nlos::read_capture(dir() + "/s9.h5").H != c.H);
    Run help = run_nlos("render --help");
    CHECK(help.code == 0);
    fs::remove(out);
}

TEST_CASE("nlos render: bad input exits 2, names file and field, writes nothing", "[cli][render][errors]") {
    write_scene(dir() + "/quad.gltf");
    write("cap.json", config());
    std::string out = dir() + "/out.h5";
    fs::remove(out);
    {  // unknown key
        write("bad.json", config(R"(, "sensor_grdi": [2, 2])"));
        expect_input_error(run_nlos("render " + dir() + "/bad.json"), "bad.json", "scan.sensor_grdi");
    }
    {  // mistyped value
        write("bad.json", config("", R"("bins": "lots")"));
        expect_input_error(run_nlos("render " + dir() + "/bad.json"), "bad.json", "time.bins");
    }
    {  // zero and negative counts
        write("bad.json", config("", R"("bins": 0)"));
        expect_input_error(run_nlos("render " + dir() + "/bad.json"), "bad.json", "time.bins");
        write("bad.json",
              std::string(R"({"scene": "quad.gltf", "scan": {"sensor_grid": [-4, 4]}, "output": "out.h5"})"));
        expect_input_error(run_nlos("render " + dir() + "/bad.json"), "bad.json", "scan.sensor_grid");
    }
    {  // missing and malformed glTF
        write("bad.json", R"({"scene": "nothere.gltf", "output": "out.h5"})");
        expect_input_error(run_nlos("render " + dir() + "/bad.json"), "nothere.gltf", "cannot open");
        write("broken.gltf", "{\"asset\": ");
        write("bad.json", R"({"scene": "broken.gltf", "output": "out.h5"})");
        expect_input_error(run_nlos("render " + dir() + "/bad.json"), "broken.gltf", "malformed");
    }
    {  // unwritable output path
        expect_input_error(run_nlos("render " + dir() + "/cap.json -o /nonexistent_nlos_dir/x.h5"),
                           "/nonexistent_nlos_dir/x.h5", "cannot write");
    }
    // No output (or temporary file) is left behind by any failed run.
    CHECK_FALSE(fs::exists(out));
    for (auto& e : fs::directory_iterator(dir())) CHECK(e.path().filename().string().find(".tmp") == std::string::npos);
}
