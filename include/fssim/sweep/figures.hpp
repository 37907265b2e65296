#pragma once
/// @file figures.hpp
/// @brief The figures of a sweep file (`figures:`), drawn by gnuplot (pngcairo) from data
/// files written by fssim: for figure NAME, `figures/NAME.dat` (the rows it plots: ok cases
/// that pass its `where`, sorted by x; one block per series value), `figures/NAME.gp` (the
/// script, runnable by hand in that folder) and `figures/NAME.png`.
///
/// - `lines` / `points`: each y column against x, one curve per value of `series`; `levels`
///   are dashed horizontal lines;
/// - `map`: the cases as squares at (x, y) coloured by z (a scattered heat map, fine for grids
///   and for random samples alike).

#include <filesystem>
#include <string>
#include <vector>

#include "fssim/sweep/spec.hpp"
#include "fssim/sweep/table.hpp"

namespace fssim::sweep {

/// The data file of figure `f` and the label of each of its blocks.
struct FigureData {
  std::string text;
  std::vector<std::string> blocks;  ///< series labels ("" without series)
  long rows = 0;
};
FigureData figureData(const SweepSpec& spec, const FigureSpec& f, const Table& t);

/// The gnuplot script of figure `f` for `data` (writes NAME.png.tmp).
std::string figureScript(const FigureSpec& f, const FigureData& data);

struct FigureOutputs {
  std::vector<std::filesystem::path> files;  ///< the PNGs made
  std::vector<std::string> notices;          ///< e.g. "gnuplot not found: figures skipped"
};

/// Writes every figure's .dat and .gp into `dir` and, with `plot`, runs gnuplot on each; a
/// PNG replaces the previous one only when gnuplot succeeded.
FigureOutputs writeFigures(const SweepSpec& spec, const Table& t, const std::filesystem::path& dir,
                           bool plot = true);

}  // namespace fssim::sweep
