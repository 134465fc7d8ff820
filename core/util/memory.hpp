#pragma once

namespace artslam {

// Peak resident set size of this process so far, in MB (getrusage).
double peak_rss_mb();

// CPU time (user + system, every thread) this process has used so far, in seconds (getrusage): with the
// wall time it tells whether a run was CPU-bound and how much of the machine it took, which a wall time alone
// on a shared machine does not.
double cpu_seconds();

}  // namespace artslam
