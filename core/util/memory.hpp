#pragma once

namespace artslam {

// Peak resident set size of this process so far, in MB (getrusage).
double peak_rss_mb();

}  // namespace artslam
