// nlos._nlos: the extension module behind the Python package nlos (python/nlos/). The library's
// errors become Python exceptions with the CLI's message: InputError -> ValueError (or
// FileNotFoundError when it names a missing input file), any other failure -> RuntimeError,
// out of memory -> MemoryError.
#include "core/fft.h"
#include "python/src/bindings.h"
#include "python/src/call.h"
#include "recon/method.h"

PYBIND11_MODULE(_nlos, m) {
    using namespace nlos::pyglue;
    m.doc() = "The C++ core of the nlos package (render, recon, analyze); use it through `import nlos`.";
    m.attr("__version__") = NLOS_VERSION;
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const nlos::InputError& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        } catch (const CallCancelled&) { PyErr_SetNone(PyExc_KeyboardInterrupt); } catch (const nlos::Error& e) {
            PyErr_SetString(PyExc_RuntimeError, e.what());
        }
    });
    // What the CLI's process does once before any command runs, done here at import so that the
    // first call does not pay it: TBB's and FFTW's thread set-up (about 2 ms: TBB reads the
    // machine's topology) and the method table.
    nlos::fft_threads();
    nlos::recon::methods();
    bind_objects(m);
    bind_arrays(m);
    bind_render(m);
    bind_recon(m);
    bind_scene(m);
    bind_analyze(m);
}
