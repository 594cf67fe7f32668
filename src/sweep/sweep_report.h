// What a sweep writes: CSV (one row per run), JSON (the runs and everything
// about the sweep), an SVG plot of RMSE against time, a text table and a
// Markdown table for docs/accuracy.md. Every format carries the same runs in
// the same order with the same numbers: floating-point values are written in
// their shortest round-trip form, so a value read back from the CSV equals the
// one read back from the JSON bit for bit.
#pragma once

#include <string>
#include <vector>

#include "sweep/sweep.h"

namespace aobox {

// Columns of the CSV, in order (the header line).
const std::vector<std::string>& sweep_csv_columns();
// Header and one row per run. Fields that do not apply to a run (K of a cache
// run, the speed-up of a Monte Carlo run, a speed-up outside the Monte Carlo
// range) are empty.
std::string sweep_csv(const SweepResult& result);

// One JSON object (sweep_json.cpp): mesh, options, reference, phase seconds,
// runs (with metrics, method statistics and the speed-up at equal RMSE),
// warnings. Non-finite values are null.
std::string sweep_json(const SweepResult& result);

// Log-log plot of RMSE against time, two panels (bake phase; whole process =
// load + build + bake), one curve per method: Monte Carlo over K, the cache
// presets, and each family of cache variations. Every marker carries
// data-panel, data-label, data-seconds and data-rmse attributes with the
// plotted values, so the picture can be checked against the CSV.
std::string sweep_svg(const SweepResult& result);

// What was baked and scored, for the headings of the text, Markdown and SVG:
// "1839 points (1839 vertices, 3674 triangles)", or for a lightmap
// "97126 covered texels of a 1024 x 1024 lightmap (6715 inside geometry,
// filled; 90411 samples baked; 272 triangles)".
std::string sweep_points_text(const SweepResult& result);

// The table and the speed-ups at equal RMSE for a terminal.
std::string sweep_text(const SweepResult& result);

// Markdown tables (runs; speed-ups) for docs/accuracy.md; `plot_link`, when
// not empty, is embedded as an image after them.
std::string sweep_markdown(const SweepResult& result, const std::string& plot_link = {});

}  // namespace aobox
