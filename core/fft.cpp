#include "core/fft.h"

#include <fftw3.h>
#include <tbb/info.h>

#include <mutex>

#include "core/error.h"

namespace nlos {

namespace {
std::mutex& plan_mutex() {
    static std::mutex m;
    return m;
}
int g_threads = 0;
}  // namespace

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
FftBuffer::~FftBuffer() { if (p_) fftwf_free(p_); }
FftBuffer::FftBuffer(FftBuffer&& o) noexcept : p_(o.p_), n_(o.n_) { o.p_ = nullptr; o.n_ = 0; }
FftBuffer& FftBuffer::operator=(FftBuffer&& o) noexcept {
    if (this != &o) {
        if (p_) fftwf_free(p_);
        p_ = o.p_; n_ = o.n_;
        o.p_ = nullptr; o.n_ = 0;
    }
    return *this;
}
void FftBuffer::zero() { for (std::size_t i = 0; i < n_; ++i) p_[i] = 0; }

FftPlan::FftPlan(const std::vector<int>& dims, int howmany, cfloat* in, cfloat* out, int sign, unsigned flags,
                 int threads) {
    int nthreads = threads > 0 ? threads : fft_threads();
    int dist = 1;
    for (int d : dims) dist *= d;
    std::lock_guard<std::mutex> lock(plan_mutex());
    fftwf_plan_with_nthreads(nthreads);
    plan_ = fftwf_plan_many_dft(static_cast<int>(dims.size()), dims.data(), howmany,
                                reinterpret_cast<fftwf_complex*>(in), nullptr, 1, dist,
                                reinterpret_cast<fftwf_complex*>(out), nullptr, 1, dist, sign, flags);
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
