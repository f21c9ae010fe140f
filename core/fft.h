// FFTW float plans wrapped as move-only objects (FINUFFT's habit): planning is serialised behind a
// mutex, a plan is made once per shape and executed on any arrays of that shape and alignment
// (fftwf_execute_dft), and batches of equal transforms go through fftwf_plan_many_dft.
#pragma once
#include <complex>
#include <cstddef>
#include <mutex>
#include <vector>

#include <fftw3.h>

namespace nlos {

using cfloat = std::complex<float>;

// Initialises FFTW's threads once (threads <= 0: TBB's default concurrency).
void fft_init_threads(int threads);
int fft_threads();

// The lock that serialises FFTW planning (FFTW's planner is not thread-safe). Hold it around any
// direct fftwf_plan_* call (real-to-complex, strided or guru plans), then adopt the plan into an
// FftPlan. Do not call fft_threads() / fft_init_threads() while holding it.
std::mutex& fft_plan_mutex();

// Aligned complex buffer from fftwf_malloc.
class FftBuffer {
public:
    FftBuffer() = default;
    explicit FftBuffer(std::size_t n);
    ~FftBuffer();
    FftBuffer(FftBuffer&& o) noexcept;
    FftBuffer& operator=(FftBuffer&& o) noexcept;
    FftBuffer(const FftBuffer&) = delete;
    FftBuffer& operator=(const FftBuffer&) = delete;
    cfloat* data() { return p_; }
    const cfloat* data() const { return p_; }
    std::size_t size() const { return n_; }
    cfloat& operator[](std::size_t i) { return p_[i]; }
    const cfloat& operator[](std::size_t i) const { return p_[i]; }
    void zero();

private:
    cfloat* p_ = nullptr;
    std::size_t n_ = 0;
};

class FftPlan {
public:
    FftPlan() = default;
    // `howmany` transforms of shape `dims` (C order), contiguous, distance prod(dims) apart.
    // sign: FFTW_FORWARD (-1) or FFTW_BACKWARD (+1). In-place if in == out.
    // threads: FFTW threads for this plan (<= 0: fft_threads()).
    FftPlan(const std::vector<int>& dims, int howmany, cfloat* in, cfloat* out, int sign,
            unsigned flags = FFTW_ESTIMATE, int threads = 0);
    // Takes ownership of a plan made directly with FFTW (under fft_plan_mutex()); run it with
    // execute() on its planned arrays (any plan kind) or execute(in, out) for complex DFTs.
    explicit FftPlan(fftwf_plan adopted) : plan_(adopted) {}
    ~FftPlan();
    FftPlan(FftPlan&& o) noexcept;
    FftPlan& operator=(FftPlan&& o) noexcept;
    FftPlan(const FftPlan&) = delete;
    FftPlan& operator=(const FftPlan&) = delete;

    // Executes on new arrays of the planned shape (must share the planned alignment: use FftBuffer).
    void execute(cfloat* in, cfloat* out) const;
    void execute() const;
    bool valid() const { return plan_ != nullptr; }

private:
    fftwf_plan plan_ = nullptr;
};

// Smallest n' >= n whose prime factors are 2, 3, 5 and 7 (fast FFT sizes).
std::size_t next_fast_size(std::size_t n);

}  // namespace nlos
