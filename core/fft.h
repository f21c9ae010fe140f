// FFTW float plans wrapped as move-only objects (FINUFFT's habit): planning is serialised behind a
// mutex, a plan is made once per shape and executed on any arrays of that shape and alignment
// (fftwf_execute_dft), and batches of equal transforms go through fftwf_plan_many_dft.
#pragma once
#include <complex>
#include <cstddef>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include <fftw3.h>

namespace nlos {

using cfloat = std::complex<float>;

// The FFTW threads of plans made from now on (threads <= 0: TBB's default concurrency); FFTW's thread
// support is initialised on the first call. Runs set it through ThreadLimit (core/threads.h).
void fft_init_threads(int threads);
int fft_threads();

// The lock that serialises FFTW planning (FFTW's planner is not thread-safe). Hold it around any
// direct fftwf_plan_* call (real-to-complex, strided or guru plans), then adopt the plan into an
// FftPlan. Do not call fft_threads() / fft_init_threads() while holding it.
std::mutex& fft_plan_mutex();

// Planning policy. FFTW_ESTIMATE's heuristic picks badly for the power-of-two shapes the methods use
// (measured on the 2-core test machine: a 512 x 512 c2c 2D FFT 11.6 ms with ESTIMATE, 1.0 ms with
// MEASURE; r2c + c2r 1024 x 512 x 512 10.1 s against 0.82 s), so plans are measured by default and
// the measurements kept on disk as FFTW wisdom: each shape is measured once per machine.
//   NLOS_FFT_PLANNER = measure (default) | patient | estimate
//   NLOS_FFTW_WISDOM = wisdom file (default $XDG_CACHE_HOME/nlos/fftw3f-<host>.wisdom, else
//                      ~/.cache/nlos/...); "none": wisdom lives in memory for this process only.
// Measured plans are chosen by timing, so two machines (or two cold runs) may pick different
// algorithms and differ in the last float bits; `estimate` is deterministic everywhere.
struct FftPolicy {
    std::string planner;      // "measure", "patient" or "estimate"
    std::string wisdom_file;  // empty: none
};
const FftPolicy& fft_policy();  // read once from the environment; throws InputError on a bad value
// Seconds this process has spent in the FFTW planner (measuring, or reading wisdom).
double fft_planning_seconds();

// Flags for FftPlan: plan with the policy's rigor (default), and the arrays hold nothing yet (the
// planner may write into them; otherwise it measures on scratch arrays of the same shape).
inline constexpr unsigned kFftPolicy = 1u << 30;
inline constexpr unsigned kFftArraysFree = 1u << 29;

// Makes a raw FFTW plan with the policy's rigor under the planner lock, `threads` FFTW threads.
// `make(flags)` plans on the arrays the plan will run on. If `arrays_free` the planner may overwrite
// them; otherwise the plan is taken from wisdom (which never touches them), after planning
// `scratch(flags)` (same problem on other arrays; the plan it returns is destroyed) to make that
// wisdom if needed, else with FFTW_ESTIMATE. New wisdom is saved to the policy's file.
// `bytes`: the transform's size; measuring one above 256 MiB announces itself on stderr (it can take
// minutes: r2c + c2r 1024 x 512 x 512 about 2 min on the 2-core machine).
fftwf_plan fft_make_plan(int threads, bool arrays_free, const std::function<fftwf_plan(unsigned)>& make,
                         const std::function<fftwf_plan(unsigned)>& scratch = {}, double bytes = 0);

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

// Asks the kernel to back [p, p + bytes) with transparent huge pages (the 2 MiB pages inside it);
// advice only, before the first touch.
void advise_huge_pages(void* p, std::size_t bytes);
// Zeroes a buffer in parallel (TBB).
void zero_buffer(FftBuffer& b);
// A buffer of n complex values (zeroed unless `zero` is false), backed by transparent huge pages
// where the kernel allows: first-touch page faults of 4 KiB pages dominate the run time of the
// FFT methods on small virtual machines (a 126 MiB array of wavefronts took 0.3 s to fault in).
FftBuffer big_buffer(std::size_t n, bool zero = true);

class FftPlan {
public:
    FftPlan() = default;
    // `howmany` transforms of shape `dims` (C order), contiguous, distance prod(dims) apart.
    // sign: FFTW_FORWARD (-1) or FFTW_BACKWARD (+1). In-place if in == out.
    // threads: FFTW threads for this plan (<= 0: fft_threads()).
    // flags: kFftPolicy (default; | kFftArraysFree when in/out hold no data yet) or explicit FFTW
    // flags. With the policy the arrays' contents survive planning: the planner measures on scratch
    // arrays (up to 512 MiB; larger transforms pass kFftArraysFree or fall back to FFTW_ESTIMATE).
    FftPlan(const std::vector<int>& dims, int howmany, cfloat* in, cfloat* out, int sign, unsigned flags = kFftPolicy,
            int threads = 0);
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
    // New-array execution of an adopted real-to-complex / complex-to-real plan.
    void execute_r2c(float* in, cfloat* out) const;
    void execute_c2r(cfloat* in, float* out) const;
    void execute() const;
    bool valid() const { return plan_ != nullptr; }

private:
    fftwf_plan plan_ = nullptr;
};

// Signed frequency index of DFT bin i of n, in numpy.fft.fftfreq's order: 0, 1, ..., ceil(n/2) - 1,
// then -floor(n/2), ..., -1. The one convention of the project: an even n's Nyquist bin n/2 is
// -n/2 (the value of that bin is the same at +n/2 and -n/2; only its sign here is a choice).
inline long fft_signed_index(std::size_t i, std::size_t n) {
    return i < (n + 1) / 2 ? static_cast<long>(i) : static_cast<long>(i) - static_cast<long>(n);
}
// Position of DFT bin i on the centred axis numpy.fft.fftshift makes: signed index s at
// s + floor(n/2), so the DC term sits at n/2.
inline std::size_t fft_centred_position(std::size_t i, std::size_t n) { return (i + n / 2) % n; }

// Smallest n' >= n whose prime factors are 2, 3, 5 and 7 (fast FFT sizes).
std::size_t next_fast_size(std::size_t n);

}  // namespace nlos
