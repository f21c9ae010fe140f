#include "dataset/manifest.h"

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "dataset/item.h"

namespace fs = std::filesystem;

namespace nlos::dataset {

namespace {
bool parse_file(const std::string& path, nlohmann::json& out) {
    std::ifstream in(path);
    if (!in) return false;
    out = nlohmann::json::parse(in, nullptr, false);
    return !out.is_discarded() && out.is_object();
}

}  // namespace

nlohmann::json rebuild_manifest(const DatasetSpec& s, const nlohmann::json& last_run) {
    std::error_code ec;
    fs::create_directories(s.output_dir, ec);
    std::string lines;
    std::size_t complete = 0, missing = 0;
    double render_seconds = 0, item_seconds = 0;
    unsigned long long paths = 0, h_entries = 0;
    std::map<std::string, std::size_t> per_family;
    nlohmann::json failures = nlohmann::json::array(), first_missing = nlohmann::json::array();
    for (std::size_t i = 0; i < s.items; ++i) {
        ItemPaths p = item_paths(s, i, nlohmann::json::object());
        nlohmann::json side;
        bool ok = parse_file(p.sidecar, side) && side.value("item", -1LL) == static_cast<long long>(i) &&
                  side.value("config_digest", std::string()) == s.digest;
        if (ok) {
            const auto& files = side["files"];
            ok = fs::exists(fs::path(s.output_dir) / files.value("capture", std::string("-")), ec) &&
                 fs::exists(fs::path(s.output_dir) / files.value("scene", std::string("-")), ec);
        }
        if (ok) {
            ++complete;
            lines += side.dump() + "\n";
            render_seconds += side["timing"].value("render_seconds", 0.0);
            item_seconds += side["timing"].value("item_seconds", 0.0);
            paths += side["totals"].value("paths", 0ULL);
            h_entries += side["totals"].value("h_entries", 0ULL);
            ++per_family[side.value("family", std::string("?"))];
            continue;
        }
        nlohmann::json fail;
        if (parse_file(p.failed, fail))
            failures.push_back(fail);
        else {
            ++missing;
            if (first_missing.size() < 20) first_missing.push_back(i);
        }
    }
    write_text((fs::path(s.output_dir) / "manifest.jsonl").string(), lines);
    nlohmann::json summary = {{"dataset", s.name},
                              {"config", s.file},
                              {"config_digest", s.digest},
                              {"seed", s.seed},
                              {"items", s.items},
                              {"complete", complete},
                              {"failed", failures.size()},
                              {"missing", missing},
                              {"first_missing", first_missing},
                              {"per_family", per_family},
                              {"render_seconds_total", render_seconds},
                              {"item_seconds_total", item_seconds},
                              {"paths_total", paths},
                              {"h_entries_total", h_entries},
                              {"failures", failures},
                              {"last_run", last_run}};
    write_text((fs::path(s.output_dir) / "summary.json").string(), summary.dump(1) + "\n");
    return summary;
}

}  // namespace nlos::dataset
