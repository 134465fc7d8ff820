// Linked into every program of a ThreadSanitizer build (ARTSLAM_TSAN), nowhere else. Debian's libtbb is not
// instrumented, so TSan cannot see how its scheduler hands a loop's chunks between workers and reports every
// TBB-run loop body as racing. With TBB capped at one thread its loops run on the thread that calls them: what
// TSan then checks is all of our own threading (the dispatch stages, the back end, the server's workers and HTTP
// threads) with the TBB loops inside it; only TBB's recycling of its task objects between our threads still
// needs a suppression (tsan.supp). Races between the chunks of one TBB loop stay unchecked here
// (docs/hardening.md).
#include <tbb/global_control.h>

namespace {
const tbb::global_control serial_tbb(tbb::global_control::max_allowed_parallelism, 1);
}  // namespace
