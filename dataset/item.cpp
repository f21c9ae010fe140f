#include "dataset/item.h"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/atomic_file.h"
#include "core/capture_io.h"
#include "core/error.h"
#include "core/progress.h"
#include "render/config.h"
#include "scenes/gltf_writer.h"

namespace fs = std::filesystem;

namespace nlos::dataset {

std::string items_dir(const DatasetSpec& s) { return (fs::path(s.output_dir) / "items").string(); }

ItemPaths item_paths(const DatasetSpec& s, std::size_t i, const nlohmann::json& capture) {
    std::size_t width = std::max<std::size_t>(6, std::to_string(s.items - 1).size());
    std::string n = std::to_string(i);
    ItemPaths p;
    p.stem = "item_" + std::string(width - n.size(), '0') + n;
    fs::path dir(items_dir(s));
    p.scene = (dir / (p.stem + ".gltf")).string();
    p.capture = (dir / (p.stem + ".h5")).string();
    p.sidecar = (dir / (p.stem + ".json")).string();
    p.failed = (dir / (p.stem + ".failed.json")).string();
    const nlohmann::json* r = capture.contains("render") ? &capture.at("render") : nullptr;
    if (r && r->value("per_bounce", false)) {
        int maxb = r->value("max_bounces", 3);
        for (int k = 3; k <= maxb; ++k) p.bounces.push_back(render::bounce_path(p.capture, k));
    }
    return p;
}

ItemPlan plan_item(const DatasetSpec& s, std::size_t i) {
    if (i >= s.items)
        throw InputError(
            "--item", "item " + std::to_string(i) + " is beyond the dataset's " + std::to_string(s.items) + " items");
    ItemPlan p;
    p.index = i;
    p.seed = item_seed(s.seed, i);
    Draw d(p.seed);
    double total = 0;
    for (auto& f : s.families) total += f.weight;
    double u = d.uniform("family") * total;
    p.family = s.families.size() - 1;
    for (std::size_t k = 0; k < s.families.size(); ++k) {
        if (u < s.families[k].weight) {
            p.family = k;
            break;
        }
        u -= s.families[k].weight;
    }
    p.scene = make_family_scene(s.families[p.family], d);
    p.capture = resolve_template(s.capture, d);
    p.paths = item_paths(s, i, p.capture);
    p.capture["scene"] = p.paths.stem + ".gltf";
    // Each item its own render and noise seed (non-negative as the capture config requires).
    p.capture["render"]["seed"] = static_cast<long long>(p.seed >> 1);
    return p;
}

void write_text(const std::string& path, const std::string& text) {
    AtomicOutput out(path);
    {
        std::FILE* f = std::fopen(out.temp_path().c_str(), "wb");
        if (!f) throw Error(path + ": cannot create file");
        bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
        ok = std::fflush(f) == 0 && ok;
        ok = std::fclose(f) == 0 && ok;
        if (!ok) throw Error(path + ": cannot write (disk full?)");
    }
    out.commit();
}

namespace {

std::string rel(const DatasetSpec& s, const std::string& path) {
    return fs::path(path).lexically_relative(s.output_dir).generic_string();
}

bool readable_json(const std::string& path, nlohmann::json* out = nullptr) {
    std::ifstream in(path);
    if (!in) return false;
    nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded()) return false;
    if (out) *out = std::move(j);
    return true;
}

// Temporary files of an interrupted write of this item (".<name>.tmp<pid>").
void remove_stale(const ItemPaths& p) {
    std::error_code ec;
    fs::path dir = fs::path(p.capture).parent_path();
    if (!fs::is_directory(dir, ec)) return;
    const std::string prefix = "." + p.stem;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        std::string name = e.path().filename().string();
        if (name.rfind(prefix, 0) == 0 && name.find(".tmp") != std::string::npos) fs::remove(e.path(), ec);
    }
    fs::remove(p.sidecar, ec);  // the commit marker goes first: a crash from here on is incomplete
    fs::remove(p.failed, ec);
}

// What was drawn for the item under which config, recorded alike in its captures and its sidecar.
nlohmann::json drawn(const DatasetSpec& s, const ItemPlan& p) {
    return {{"config_digest", s.digest},
            {"family", s.families[p.family].name},
            {"params", p.scene.params},
            {"objects", p.scene.objects}};
}

void annotate(Capture& c, const DatasetSpec& s, const ItemPlan& p) {
    nlohmann::json& info = c.scene_info;
    if (info.contains("render")) info["render"].erase("seconds");  // timings go to the sidecar
    info["config_file"] = p.paths.stem + ".json";
    info["scene_file"] = p.paths.stem + ".gltf";
    info["dataset"] = drawn(s, p);
    info["dataset"].update({{"name", s.name}, {"seed", s.seed}, {"item", p.index}, {"item_seed", p.seed}});
}

}  // namespace

bool item_complete(const DatasetSpec& s, const ItemPlan& plan) {
    nlohmann::json side;
    if (!readable_json(plan.paths.sidecar, &side) || !side.is_object()) return false;
    if (side.value("item", -1LL) != static_cast<long long>(plan.index)) return false;
    if (side.value("seed", 0ULL) != plan.seed) return false;
    if (side.value("config_digest", std::string()) != s.digest) return false;
    if (!readable_json(plan.paths.scene)) return false;
    std::vector<std::string> caps{plan.paths.capture};
    caps.insert(caps.end(), plan.paths.bounces.begin(), plan.paths.bounces.end());
    for (const std::string& c : caps) {
        try {
            read_capture(c);  // validates the schema and the sizes
        } catch (const std::exception&) { return false; }
    }
    return true;
}

nlohmann::json render_item(const DatasetSpec& s, const ItemPlan& p, const render::RenderRun& run, Comm* comm) {
    Timer timer;
    const int rank = comm ? comm->rank() : 0, size = comm ? comm->size() : 1;
    if (rank == 0) {
        std::error_code ec;
        fs::create_directories(items_dir(s), ec);
        remove_stale(p.paths);
        scenes::write_gltf(p.scene.scene, p.paths.scene);
    }
    if (comm) comm->barrier();  // the scene file is there for every rank
    render::RenderConfig cfg = render::parse_render_config(p.capture, p.paths.sidecar, items_dir(s));
    render::Scene scene = render::Scene::load_gltf(cfg.scene_path, cfg.wall, cfg.wall_given);
    render::RenderPlan plan = render::plan_render(scene, std::move(cfg), run);
    const std::size_t L = plan.scan.laser_grid.size();
    render::IntegratorResult R;
    if (size == 1) {
        R = render::integrate_range(scene, plan, 0, L);
    } else {
        std::size_t b = L * static_cast<std::size_t>(rank) / size, e = L * static_cast<std::size_t>(rank + 1) / size;
        render::IntegratorResult part = render::integrate_range(scene, plan, b, e);
        std::vector<double> mine;
        if (part.F.empty())
            mine = std::move(part.H);
        else {
            const double* f = reinterpret_cast<const double*>(part.F.data());
            mine.assign(f, f + 2 * part.F.size());
        }
        std::vector<double> counts =
            comm->sum({static_cast<double>(part.paths), static_cast<double>(part.rays),
                       static_cast<double>(part.pieces), static_cast<double>(part.deterministic_rays)});
        std::vector<double> all = comm->gather(mine);
        if (rank != 0) return nullptr;
        R = part;
        R.laser_begin = 0;
        R.lasers = L;
        R.paths = static_cast<std::uint64_t>(counts[0]);
        R.rays = static_cast<std::uint64_t>(counts[1]);
        R.pieces = static_cast<std::uint64_t>(counts[2]);
        R.deterministic_rays = static_cast<std::uint64_t>(counts[3]);
        R.deterministic = plan.opt.estimator != render::Estimator::MonteCarlo;
        if (plan.opt.frequencies.empty()) {
            R.H = std::move(all);
        } else {
            R.H.clear();
            R.F.resize(all.size() / 2);
            for (std::size_t k = 0; k < R.F.size(); ++k) R.F[k] = {all[2 * k], all[2 * k + 1]};
        }
    }
    double render_seconds = timer.seconds();
    render::RenderOutput out = render::finish_render(scene, plan, R);
    annotate(out.capture, s, p);
    write_capture(p.paths.capture, out.capture);
    nlohmann::json bounce_files = nlohmann::json::array();
    for (std::size_t k = 0; k < out.per_bounce.size(); ++k) {
        annotate(out.per_bounce[k], s, p);
        write_capture(p.paths.bounces.at(k), out.per_bounce[k]);
        bounce_files.push_back(rel(s, p.paths.bounces[k]));
    }
    const nlohmann::json& gt = out.capture.scene_info["ground_truth"];
    nlohmann::json side = drawn(s, p);
    side.update(
        {{"item", p.index},
         {"seed", p.seed},
         {"dataset", s.name},
         {"capture_config", p.capture},
         {"files", {{"scene", rel(s, p.paths.scene)}, {"capture", rel(s, p.paths.capture)}, {"bounces", bounce_files}}},
         {"totals",
          {{"paths", out.paths},
           {"rays", out.rays},
           {"laser_points", L},
           {"sensor_points", plan.scan.sensor_grid.size()},
           {"bins", plan.cfg.bins},
           {"h_entries", out.capture.H.size() + out.capture.Hf.size()},
           {"hidden_triangles", scene.hidden_triangle_count()},
           {"hidden_area", scene.hidden_area()},
           {"gt_hit_fraction", gt.value("hit_fraction", 0.0)}}},
         {"timing",
          {{"render_seconds", render_seconds},
           {"item_seconds", timer.seconds()},
           {"ranks", size},
           {"threads", run.threads}}}});
    write_text(p.paths.sidecar, side.dump(1) + "\n");
    return side;
}

}  // namespace nlos::dataset
