#include "core/fft.h"

#include <fftw3.h>
#include <sys/mman.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>

#include "core/atomic_file.h"
#include "core/error.h"

namespace nlos {

namespace {
std::mutex& plan_mutex() {
    static std::mutex m;
    return m;
}
std::atomic<int> g_threads{0};  // written under plan_mutex(), read anywhere
std::atomic<double> g_planning_s{0.0};
bool g_wisdom_loaded = false;  // under plan_mutex()

FftPolicy read_policy() {
    FftPolicy p;
    const char* pl = std::getenv("NLOS_FFT_PLANNER");
    p.planner = pl && *pl ? pl : "measure";
    if (p.planner != "measure" && p.planner != "patient" && p.planner != "estimate")
        throw InputError("NLOS_FFT_PLANNER", "unknown planner '" + p.planner + "' (measure, patient or estimate)");
    const char* w = std::getenv("NLOS_FFTW_WISDOM");
    if (w) {
        p.wisdom_file = std::string(w) == "none" ? "" : w;
    } else {
        const char* xdg = std::getenv("XDG_CACHE_HOME");
        const char* home = std::getenv("HOME");
        std::string dir = xdg && *xdg ? std::string(xdg) : home && *home ? std::string(home) + "/.cache" : "";
        char host[256] = "host";
        gethostname(host, sizeof host - 1);
        host[sizeof host - 1] = 0;
        if (!dir.empty()) p.wisdom_file = dir + "/nlos/fftw3f-" + host + ".wisdom";
    }
    return p;
}

unsigned rigor(const FftPolicy& p) {
    return p.planner == "patient" ? FFTW_PATIENT : p.planner == "estimate" ? FFTW_ESTIMATE : FFTW_MEASURE;
}

// Both under plan_mutex(). Wisdom files are merged (read back, then written whole under a temporary
// name and renamed), so processes sharing one file only ever add to it.
void load_wisdom(const FftPolicy& p) {
    if (g_wisdom_loaded) return;
    g_wisdom_loaded = true;
    if (!p.wisdom_file.empty()) fftwf_import_wisdom_from_filename(p.wisdom_file.c_str());  // absent or bad: ignored
}
void save_wisdom(const FftPolicy& p) {
    if (p.wisdom_file.empty()) return;
    static bool warned = false;
    std::error_code ec;
    std::filesystem::path f(p.wisdom_file);
    if (f.has_parent_path()) std::filesystem::create_directories(f.parent_path(), ec);
    fftwf_import_wisdom_from_filename(p.wisdom_file.c_str());
    TempFile tmp_file(p.wisdom_file + ".tmp." + std::to_string(getpid()));
    const std::string& tmp = tmp_file.path();
    bool ok = fftwf_export_wisdom_to_filename(tmp.c_str()) != 0;
    if (ok) {
        std::filesystem::rename(tmp, f, ec);
        ok = !ec;
        if (ok) tmp_file.release();
    }
    if (!ok) {
        if (!warned)
            std::fprintf(stderr, "nlos: cannot save FFTW wisdom to %s (plans will be measured again next run)\n",
                         p.wisdom_file.c_str());
        warned = true;
    }
}
}  // namespace

const FftPolicy& fft_policy() {
    static const FftPolicy p = read_policy();
    return p;
}

double fft_planning_seconds() { return g_planning_s.load(); }

fftwf_plan fft_make_plan(int threads, bool arrays_free, const std::function<fftwf_plan(unsigned)>& make,
                         const std::function<fftwf_plan(unsigned)>& scratch, double bytes) {
    const FftPolicy& pol = fft_policy();
    const unsigned r = rigor(pol);
    if (threads <= 0) threads = fft_threads();  // before the lock (it may take it)
    std::lock_guard<std::mutex> lock(plan_mutex());
    auto t0 = std::chrono::steady_clock::now();
    fftwf_plan_with_nthreads(threads);
    load_wisdom(pol);
    fftwf_plan p = nullptr;
    bool measured = false;
    auto announce = [&] {
        if (bytes > 256.0 * 1024 * 1024)
            std::fprintf(stderr,
                         "nlos: measuring FFT plans for a %.1f GiB transform, once per machine (kept in %s; "
                         "NLOS_FFT_PLANNER=estimate skips this)\n",
                         bytes / (1024.0 * 1024 * 1024), pol.wisdom_file.empty() ? "memory" : pol.wisdom_file.c_str());
    };
    if (r == FFTW_ESTIMATE) {
        p = make(FFTW_ESTIMATE);
    } else if (arrays_free) {
        p = make(r | FFTW_WISDOM_ONLY);
        if (!p) {
            announce();
            p = make(r);
            measured = true;
        }
    } else {
        p = make(r | FFTW_WISDOM_ONLY);
        if (!p && scratch) {
            announce();
            if (fftwf_plan q = scratch(r)) {
                fftwf_destroy_plan(q);
                measured = true;
                p = make(r | FFTW_WISDOM_ONLY);
            }
        }
        if (!p) p = make(FFTW_ESTIMATE);
    }
    if (measured) save_wisdom(pol);
    double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    double cur = g_planning_s.load();
    while (!g_planning_s.compare_exchange_weak(cur, cur + dt)) {}
    return p;
}

std::mutex& fft_plan_mutex() { return plan_mutex(); }

void fft_init_threads(int threads) {
    std::lock_guard<std::mutex> lock(plan_mutex());
    static bool inited = false;
    if (!inited) {
        fftwf_init_threads();
        inited = true;
    }
    g_threads = threads > 0 ? threads : tbb::info::default_concurrency();
}

int fft_threads() {
    if (g_threads == 0) fft_init_threads(0);
    return g_threads;
}

FftBuffer::FftBuffer(std::size_t n) : n_(n) {
    p_ = reinterpret_cast<cfloat*>(fftwf_malloc(sizeof(cfloat) * (n ? n : 1)));
    if (!p_) throw Error("out of memory allocating an FFT buffer of " + std::to_string(n) + " complex values");
}
FftBuffer::~FftBuffer() {
    if (p_) fftwf_free(p_);
}
FftBuffer::FftBuffer(FftBuffer&& o) noexcept : p_(o.p_), n_(o.n_) {
    o.p_ = nullptr;
    o.n_ = 0;
}
FftBuffer& FftBuffer::operator=(FftBuffer&& o) noexcept {
    if (this != &o) {
        if (p_) fftwf_free(p_);
        p_ = o.p_;
        n_ = o.n_;
        o.p_ = nullptr;
        o.n_ = 0;
    }
    return *this;
}
void FftBuffer::zero() {
    for (std::size_t i = 0; i < n_; ++i) p_[i] = 0;
}

void zero_buffer(FftBuffer& b) {
    const std::size_t n = b.size(), chunk = std::size_t(1) << 20;
    tbb::parallel_for(std::size_t(0), (n + chunk - 1) / chunk, [&](std::size_t c) {
        std::size_t e = std::min(n, (c + 1) * chunk);
        std::fill(b.data() + c * chunk, b.data() + e, cfloat(0));
    });
}

void advise_huge_pages(void* p, std::size_t bytes) {
#ifdef MADV_HUGEPAGE
    const std::uintptr_t page = std::uintptr_t(1) << 21;
    std::uintptr_t lo = reinterpret_cast<std::uintptr_t>(p), hi = lo + bytes;
    std::uintptr_t a = (lo + page - 1) & ~(page - 1), e = hi & ~(page - 1);
    if (e > a) madvise(reinterpret_cast<void*>(a), e - a, MADV_HUGEPAGE);  // advice only: failure is harmless
#endif
}

FftBuffer big_buffer(std::size_t n, bool zero) {
    FftBuffer b(n);
    advise_huge_pages(b.data(), n * sizeof(cfloat));
    if (zero) zero_buffer(b);
    return b;
}

FftPlan::FftPlan(const std::vector<int>& dims, int howmany, cfloat* in, cfloat* out, int sign, unsigned flags,
                 int threads) {
    int nthreads = threads > 0 ? threads : fft_threads();
    int dist = 1;
    for (int d : dims) dist *= d;
    auto plan_on = [&](cfloat* a, cfloat* b, unsigned f) {
        return fftwf_plan_many_dft(static_cast<int>(dims.size()), dims.data(), howmany,
                                   reinterpret_cast<fftwf_complex*>(a), nullptr, 1, dist,
                                   reinterpret_cast<fftwf_complex*>(b), nullptr, 1, dist, sign, f);
    };
    if (flags & kFftPolicy) {
        const std::size_t n = static_cast<std::size_t>(dist) * static_cast<std::size_t>(howmany);
        const bool in_place = in == out;
        const std::size_t bytes = sizeof(cfloat) * n * (in_place ? 1 : 2);
        std::function<fftwf_plan(unsigned)> scratch;
        if (bytes <= (std::size_t(512) << 20))
            scratch = [&](unsigned f) {  // same alignment as the callers' FftBuffers (both fftwf_malloc)
                FftBuffer a(n), b(in_place ? 0 : n);
                return plan_on(a.data(), in_place ? a.data() : b.data(), f);
            };
        plan_ = fft_make_plan(
            nthreads, (flags & kFftArraysFree) != 0, [&](unsigned f) { return plan_on(in, out, f); }, scratch,
            static_cast<double>(bytes));
    } else {
        std::lock_guard<std::mutex> lock(plan_mutex());
        fftwf_plan_with_nthreads(nthreads);
        plan_ = plan_on(in, out, flags);
    }
    if (!plan_) throw Error("FFTW could not make a plan");
}
FftPlan::~FftPlan() {
    if (plan_) {
        std::lock_guard<std::mutex> lock(plan_mutex());
        fftwf_destroy_plan(plan_);
    }
}
FftPlan::FftPlan(FftPlan&& o) noexcept : plan_(o.plan_) { o.plan_ = nullptr; }
FftPlan& FftPlan::operator=(FftPlan&& o) noexcept {
    if (this != &o) {
        if (plan_) {
            std::lock_guard<std::mutex> lock(plan_mutex());
            fftwf_destroy_plan(plan_);
        }
        plan_ = o.plan_;
        o.plan_ = nullptr;
    }
    return *this;
}
void FftPlan::execute(cfloat* in, cfloat* out) const {
    fftwf_execute_dft(plan_, reinterpret_cast<fftwf_complex*>(in), reinterpret_cast<fftwf_complex*>(out));
}
void FftPlan::execute_r2c(float* in, cfloat* out) const {
    fftwf_execute_dft_r2c(plan_, in, reinterpret_cast<fftwf_complex*>(out));
}
void FftPlan::execute_c2r(cfloat* in, float* out) const {
    fftwf_execute_dft_c2r(plan_, reinterpret_cast<fftwf_complex*>(in), out);
}
void FftPlan::execute() const { fftwf_execute(plan_); }

std::size_t next_fast_size(std::size_t n) {
    if (n <= 1) return 1;
    for (std::size_t m = n;; ++m) {
        std::size_t r = m;
        for (std::size_t p : {2, 3, 5, 7})
            while (r % p == 0) r /= p;
        if (r == 1) return m;
    }
}

}  // namespace nlos
