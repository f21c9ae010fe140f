#include "dataset/runner.h"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/format.h"
#include "core/progress.h"
#include "dataset/item.h"
#include "dataset/manifest.h"

namespace fs = std::filesystem;

namespace nlos::dataset {

nlohmann::json RunStats::to_json() const {
    nlohmann::json f = nlohmann::json::array();
    for (auto& [i, e] : failures) f.push_back({{"item", i}, {"error", e}});
    return {{"assigned", assigned}, {"rendered", rendered}, {"skipped", skipped}, {"failed", failed},
            {"left", left},         {"seconds", seconds},   {"failures", f}};
}

void parse_shard(const std::string& text, std::size_t& k, std::size_t& n) {
    auto slash = text.find('/');
    try {
        if (slash == std::string::npos) throw std::invalid_argument("no slash");
        std::size_t a = 0, b = 0;
        long long kk = std::stoll(text.substr(0, slash), &a), nn = std::stoll(text.substr(slash + 1), &b);
        if (a != slash || b != text.size() - slash - 1 || kk < 0 || nn < 1 || kk >= nn)
            throw std::invalid_argument("range");
        k = static_cast<std::size_t>(kk);
        n = static_cast<std::size_t>(nn);
    } catch (const std::exception&) {
        throw InputError("--shard", "must be k/n with 0 <= k < n, got \"" + text + "\"");
    }
}

namespace {
void write_failure(const std::string& path, std::size_t item, const std::string& error, bool input) {
    nlohmann::json j = {{"item", item}, {"error", error}, {"kind", input ? "input" : "error"}};
    try {
        AtomicOutput out(path);
        std::ofstream(out.temp_path()) << j.dump() << "\n";
        out.commit();
    } catch (const std::exception&) {
        // The failure is still counted and reported in this run's summary.
    }
}
}  // namespace

RunStats run_dataset(const DatasetSpec& s, const RunOptions& o, Comm& comm) {
    Timer timer;
    RunStats st;
    std::vector<std::size_t> list;
    if (!o.only.empty()) {
        for (std::size_t i : o.only)
            if (i >= s.items)
                throw InputError("--item", "item " + std::to_string(i) + " is beyond the dataset's " +
                                               std::to_string(s.items) + " items");
        list = o.only;
    } else {
        for (std::size_t i = o.shard; i < s.items; i += o.shards) list.push_back(i);
    }
    const bool split = o.split_points && comm.size() > 1;
    std::vector<std::size_t> mine;
    for (std::size_t p = 0; p < list.size(); ++p)
        if (split || p % static_cast<std::size_t>(comm.size()) == static_cast<std::size_t>(comm.rank()))
            mine.push_back(list[p]);
    if (comm.rank() == 0) {
        std::error_code ec;
        fs::create_directories(items_dir(s), ec);
        if (ec) throw InputError(s.output_dir, "cannot create the output folder: " + ec.message());
        check_output_path((fs::path(s.output_dir) / "manifest.jsonl").string());
    }
    comm.barrier();
    st.assigned = split && comm.rank() != 0 ? 0 : mine.size();
    render::RenderRun run;
    run.threads = o.threads;
    run.quiet = true;
    const std::string who = comm.size() > 1 && !split ? "[rank " + std::to_string(comm.rank()) + "] " : "";
    std::size_t attempted = 0;  // on every rank alike in split mode, so that all stop together
    for (std::size_t n = 0; n < mine.size(); ++n) {
        std::size_t i = mine[n];
        if (o.limit > 0 && attempted >= o.limit) {
            if (!split || comm.rank() == 0) st.left = mine.size() - n;
            break;
        }
        ItemPlan plan = plan_item(s, i);
        bool done = false;
        if (comm.rank() == 0 || !split) done = !o.force && item_complete(s, plan);
        if (split) done = comm.broadcast(done ? "1" : "0") == "1";
        if (done) {
            if (!split || comm.rank() == 0) ++st.skipped;
            continue;
        }
        ++attempted;
        if (split) {
            nlohmann::json side = render_item(s, plan, run, &comm);
            if (comm.rank() == 0) {
                ++st.rendered;
                if (!o.quiet)
                    std::fprintf(stderr, "dataset: %s (%s) in %s on %d ranks\n", plan.paths.stem.c_str(),
                                 s.families[plan.family].name.c_str(),
                                 format_seconds(side["timing"]["item_seconds"].get<double>()).c_str(), comm.size());
            }
            continue;
        }
        try {
            nlohmann::json side = render_item(s, plan, run, nullptr);
            ++st.rendered;
            if (!o.quiet)
                std::fprintf(stderr, "%sdataset: %s (%s) in %s [%zu/%zu]\n", who.c_str(), plan.paths.stem.c_str(),
                             s.families[plan.family].name.c_str(),
                             format_seconds(side["timing"]["item_seconds"].get<double>()).c_str(), n + 1, mine.size());
        } catch (const std::exception& e) {
            bool input = dynamic_cast<const InputError*>(&e) != nullptr;
            ++st.failed;
            st.failures.push_back({i, e.what()});
            write_failure(plan.paths.failed, i, e.what(), input);
            std::fprintf(stderr, "%sdataset: %s failed: %s\n", who.c_str(), plan.paths.stem.c_str(), e.what());
        }
    }
    comm.barrier();  // idle (not spinning) until every rank is done
    std::vector<double> c =
        comm.sum({double(st.assigned), double(st.rendered), double(st.skipped), double(st.failed), double(st.left)});
    st.assigned = static_cast<std::size_t>(c[0]);
    st.rendered = static_cast<std::size_t>(c[1]);
    st.skipped = static_cast<std::size_t>(c[2]);
    st.failed = static_cast<std::size_t>(c[3]);
    st.left = static_cast<std::size_t>(c[4]);
    st.seconds = timer.seconds();
    return st;
}

}  // namespace nlos::dataset
