#include "dataset/spec.h"

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "core/config.h"
#include "core/error.h"
#include "render/config.h"
#include "render/sampling.h"

namespace fs = std::filesystem;

namespace nlos::dataset {

namespace {
std::string hex64(std::uint64_t v) {
    std::ostringstream o;
    o << std::hex << std::setw(16) << std::setfill('0') << v;
    return o.str();
}
}  // namespace

DatasetSpec parse_dataset_spec(const nlohmann::json& j, const std::string& file, const std::string& base_dir,
                               const std::string& output_override) {
    if (!j.is_object()) throw InputError(file, "dataset config must be a JSON object");
    // The capture template is checked by the renderer's own strict parser (below), not here.
    nlohmann::json top = j;
    top.erase("capture");
    ConfigNode root = ConfigNode::from_json(top, file);
    DatasetSpec s;
    s.file = file;
    s.json = j;
    s.name = root.get_string("name", fs::path(file).stem().string());
    long long seed = root.get_int("seed", 1);
    if (seed < 0) throw InputError(root.where("seed"), "must be non-negative");
    s.seed = static_cast<std::uint64_t>(seed);
    long long items = root.require_int("items");
    if (items < 1 || items > 100000000LL) throw InputError(root.where("items"), "must be between 1 and 10^8");
    s.items = static_cast<std::size_t>(items);
    std::string out = output_override.empty() ? root.get_string("output_dir", "") : output_override;
    if (!output_override.empty() && root.has("output_dir")) root.raw("output_dir");
    if (out.empty()) throw InputError(root.where("output_dir"), "no output folder: give \"output_dir\" or -o");
    fs::path op(out);
    if (output_override.empty() && op.is_relative() && !base_dir.empty()) op = fs::path(base_dir) / op;
    s.output_dir = op.lexically_normal().string();

    if (!root.has("families")) throw InputError(root.where("families"), "missing: give a list of scene families");
    const auto& fams = root.raw("families");
    if (!fams.is_array() || fams.empty()) throw InputError(root.where("families"), "must be a non-empty list");
    std::uint64_t model_hash = 0;
    for (std::size_t i = 0; i < fams.size(); ++i) {
        ConfigNode fn = ConfigNode::from_json(fams[i], file + ": families[" + std::to_string(i) + "]");
        if (!fams[i].is_object()) throw InputError(fn.where(), "must be an object");
        s.families.push_back(parse_family(fn, base_dir));
        fn.check_unused();
        for (const ModelMesh& m : s.families.back().models) {
            std::ifstream in(m.file, std::ios::binary);
            std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
            model_hash = hash_key(std::to_string(model_hash) + bytes);
        }
    }

    if (j.contains("capture")) {
        s.capture = j.at("capture");
        if (!s.capture.is_object())
            throw InputError(file + ": capture", "must be an object (a capture config template)");
    }
    const std::string cw = file + ": capture";
    for (const char* k : {"scene", "output"})
        if (s.capture.contains(k)) throw InputError(cw + "." + k, "is set per item by the dataset; remove it");
    check_template(s.capture, cw);
    // The capture config at every extreme, parsed as the renderer will parse each item's.
    for (nlohmann::json v : template_variants(s.capture)) {
        v["scene"] = "item.gltf";
        render::parse_render_config(v, cw, base_dir);
    }
    // Every item's drawn capture config (ranges can combine into invalid configs, e.g. ambient
    // light with a zero photon budget): a few microseconds per item.
    for (std::size_t i = 0; i < s.items; ++i) {
        nlohmann::json v = resolve_template(s.capture, Draw(item_seed(s.seed, i)));
        v["scene"] = "item.gltf";
        render::parse_render_config(v, cw + " (item " + std::to_string(i) + ")", base_dir);
    }
    root.check_unused();

    nlohmann::json fam = nlohmann::json::array();
    for (auto& f : s.families) fam.push_back(f.to_json());
    nlohmann::json key = {{"seed", s.seed}, {"families", fam}, {"capture", s.capture}};
    s.digest = hex64(hash_key(key.dump()) ^ render::mix64(model_hash));
    return s;
}

DatasetSpec load_dataset_spec(const std::string& path, const std::string& output_override) {
    ConfigNode n = ConfigNode::load(path);
    std::string base = fs::path(path).parent_path().string();
    return parse_dataset_spec(n.json(), path, base, output_override);
}

}  // namespace nlos::dataset
