// The call running on each worker thread (python/src/call.h); it is also the observer of the
// Progress objects that thread constructs (core/progress.h), which is how progress reports and
// Ctrl-C reach the library's long loops.
#include "python/src/call.h"

namespace nlos::pyglue {

namespace {
thread_local CallState* t_call = nullptr;
}  // namespace

CallState* current_call() { return t_call; }

void set_current_call(CallState* s) {
    t_call = s;
    set_progress_observer(s);
}

}  // namespace nlos::pyglue
