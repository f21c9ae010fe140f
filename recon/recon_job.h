// One reconstruction run as both front ends make it: `nlos recon` (apps/cmd_recon.cpp) and
// nlos.recon() (python/src/bind_recon.cpp). A ReconJob holds every parameter of the run (its
// fields are filled from recon_options(), the one declaration of the parameters) and its steps:
// check -> read (or take a capture) -> background and method (MethodInfo::run) -> record -> write.
// The front ends only parse their arguments into it and map its errors to exit codes or Python
// exceptions.
#pragma once
#include <cstddef>
#include <string>
#include <variant>
#include <vector>

#include "core/capture.h"
#include "core/capture_io.h"
#include "core/fft.h"
#include "core/volume.h"
#include "recon/method.h"

namespace nlos::recon {

struct ReconJob {
    std::string input;             // the capture file ("" when the caller holds the capture)
    std::string output, png, exr;  // the volume file and the view prefixes ("": none)
    Params p;                      // the method's parameters (Params::method included)
    MatReadOptions mat;            // how a .mat capture is read (recorded for any capture)
    std::size_t skip_bins = 0;     // the first bins zeroed before any method sees them
    double max_memory_gib = 0;     // --max-memory as given (GiB; 0: the available memory)

    // The checks that need no capture, in this order: the method's name, --threads, --max-memory
    // (converted to p.max_memory_bytes), then the output paths. Sets p.input_path to `input`.
    // Returns the method.
    const MethodInfo& check();
    // --skip-bins against the capture: a time-domain capture with more bins than it zeroes.
    void check_capture(const Capture& c) const;
    // Zeroes the first skip_bins bins of c (check_capture first).
    void skip(Capture& c) const;
    // The capture as the methods see it: read_capture(input, mat), checked and skipped.
    Capture read() const;
    // The capture as method m sees it: for a method that streams (MethodInfo::streams) a tal HDF5
    // file's H stays in the file (read_capture_streamed, its first skip_bins bins read as zero);
    // otherwise read().
    Capture read(const MethodInfo& m) const;
    // The method on c (already skipped), its Volume.info completed with the run's records: the
    // input, the FFT policy and this call's planning time, the input preparation.
    Volume run(const MethodInfo& m, const Capture& c, const FftPolicy& fft) const;
    // On stderr (unless quiet): how long this run spent measuring FFT plans, when above 2 s.
    void note_fft_planning(const FftPolicy& fft, const Volume& v) const;
    // The files check() refuses to overwrite badly: the volume and the first view of each prefix.
    std::vector<std::string> output_files() const;
    // The volume file (when `output` is set).
    void write_volume_file(const Volume& v) const;
    // The views (png / exr prefixes); returns the files written.
    std::vector<std::string> write_views(const Volume& v) const;
    // The one-line summary `nlos recon` prints: method, voxels, times, peak memory, output.
    std::string summary(const Volume& v, double seconds) const;
};

// --- The parameters: one declaration each ------------------------------------------------------

// What an option holds and how each front end reads it.
enum class OptionType {
    Path,            // a file or prefix (CLI: text; Python: str or os.PathLike)
    Text,            // a word (CLI: text; Python: str)
    TextOrNumber,    // a word or a number (Python also takes a number, spelled as the CLI gets it)
    Flag,            // present or not (CLI: a flag; Python: True / False)
    Boolean,         // true | false (CLI: a value; Python: True / False)
    Integer,         // an int, checked by the job or the method
    Count,           // a non-negative count (size_t), at least `min`
    Number,          // a double
    NumberOrAuto,    // a double, or auto (NaN)
    PositiveOrAuto,  // a positive double, or auto (NaN); checked as it is parsed
};

// Where the option's value lives in a ReconJob (one accessor of the field's type).
template <class T>
using JobField = T& (*)(ReconJob&);
using JobFieldRef =
    std::variant<JobField<std::string>, JobField<bool>, JobField<int>, JobField<std::size_t>, JobField<double>>;

enum class OptionPlace {
    Positional,  // CLI: a positional argument; Python: a positional argument of recon()
    Required,    // CLI: a required option; Python: a keyword (optional there)
    Optional,
};

struct ReconOption {
    std::string flags;  // the CLI's spelling, as CLI11 takes it: "capture", "--method", "-o,--output"
    std::string unit;   // "m", "GiB", "ps", "" (recorded for tables; the help text says it too)
    OptionType type;
    JobFieldRef field;
    std::string help;  // the help text of `nlos recon --help`, defaults included
    OptionPlace place = OptionPlace::Optional;
    bool mat = false;   // a .mat reading option (applies when the capture is read from a file)
    long long min = 0;  // Count: the least value accepted

    std::string name() const;     // the long flag without dashes: "output", "x-min"
    std::string flag() const;     // the long flag: "--output", "--x-min"
    std::string keyword() const;  // the Python keyword: "output", "x_min"
};

// Every parameter of a reconstruction run, in the order of `nlos recon --help`.
const std::vector<ReconOption>& recon_options();

// The value an option's field holds in `job`, written as the help quotes defaults ("auto" for NaN,
// "true" / "false" for flags).
std::string option_value_text(const ReconOption& o, const ReconJob& job);

// The .mat options named in one error, for a capture that is not read from a file: `keywords`
// names them as Python keywords (else as flags). InputError on the first one's flag.
[[noreturn]] void throw_mat_options_need_a_file(bool keywords, const std::string& hint);

// A number as the help texts quote it ("auto" for NaN, else the shortest decimal form of <<).
std::string help_number(double v);

}  // namespace nlos::recon
