// stats.cpp - percentiles (stats.h).
#include <algorithm>
#include <cmath>
#include <limits>

#include "brixel_conformance/stats.h"

namespace bxc {

double median(std::vector<double> values) { return percentile(values, 0.5); }

double percentile(std::vector<double>& values, double q) {
    if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
    q = std::min(1.0, std::max(0.0, q));
    double pos = q * double(values.size() - 1);
    size_t lo = size_t(std::floor(pos));
    size_t hi = std::min(values.size() - 1, lo + 1);
    std::nth_element(values.begin(), values.begin() + lo, values.end());
    double a = values[lo];
    if (hi == lo) return a;
    double b = *std::min_element(values.begin() + lo + 1, values.end());  // next order statistic
    return a + (pos - double(lo)) * (b - a);
}

Summary summarize(std::vector<double>& values) {
    Summary s;
    s.count = values.size();
    s.p50 = percentile(values, 0.50);
    s.p99 = percentile(values, 0.99);
    s.max = values.empty() ? std::numeric_limits<double>::quiet_NaN()
                           : *std::max_element(values.begin(), values.end());
    return s;
}

}  // namespace bxc
