#pragma once
// fisherkit::analysis — everything in one include.
#include "fisherkit/analysis/csv.hpp"
#include "fisherkit/analysis/errors.hpp"
#include "fisherkit/analysis/gnuplot.hpp"
#include "fisherkit/analysis/inversion.hpp"
#include "fisherkit/analysis/output.hpp"
#include "fisherkit/analysis/runs.hpp"
#include "fisherkit/analysis/statistics.hpp"
