/* This file is part of volbake; see vb.h for version/license details */
/* The last line of defence: an exception that escapes every adapter's try (one thrown on
 * a library's own thread, e.g. TBB's, when --max-memory runs out) would call
 * std::terminate and abort with a core.  Instead: remove the partial outputs (SPEC §5),
 * say what happened in one line, and exit with the SPEC §6 code. */
#include "io_internal.h"
#include "io_module.h"

#include <cstdio>
#include <exception>
#include <new>
#include <unistd.h>

namespace {

[[noreturn]] void on_terminate()
{
    vb_output_cleanup_all();
    int code = 3;
    const char* what = "an exception escaped";
    try {
        std::exception_ptr e = std::current_exception();
        if (e)
            std::rethrow_exception(e);
    } catch (const std::bad_alloc&) {
        code = 5, what = "out of memory (in a library thread)";
    } catch (const std::exception& e) {
        std::fprintf(stderr, "volbake: error: internal error: %s\n", e.what());
        _exit(code);
    } catch (...) {
    }
    std::fprintf(stderr, "volbake: error: %s\n", what);
    _exit(code);
}

} // namespace

extern "C" void vbm_guard_uncaught(void) { std::set_terminate(on_terminate); }
