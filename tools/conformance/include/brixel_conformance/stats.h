// stats.h - summaries of error samples.
#ifndef BRIXEL_CONFORMANCE_STATS_H
#define BRIXEL_CONFORMANCE_STATS_H

#include <cstddef>
#include <vector>

namespace bxc {

struct Summary {
    size_t count = 0;  // samples
    double p50 = 0;    // median; NaN when count == 0
    double p99 = 0;    // 99th percentile; NaN when count == 0
    double max = 0;    // largest sample; NaN when count == 0
};

// Percentile q in [0, 1] of the samples, linearly interpolated between order statistics
// (position q * (n - 1) in the sorted samples). `values` is reordered. NaN when empty.
double percentile(std::vector<double>& values, double q);

// The median (percentile 0.5: the mean of the two middle values for an even count) of a copy of the
// samples. NaN when empty.
double median(std::vector<double> values);

// count, p50, p99 and max of the samples (reordered).
Summary summarize(std::vector<double>& values);

}  // namespace bxc

#endif
