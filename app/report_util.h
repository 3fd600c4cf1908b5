#pragma once
// Small pieces the written reports share (reproduce, sweep): number
// formatting, the machine's description and drawing a figure into a PNG.
#include <functional>
#include <string>

namespace rodcarry {

std::string fixed(double v, int decimals);
// "AMD EPYC, 2 cores, 24 GiB RAM, no GPU used, OpenBLAS Haswell
// (OPENBLAS_CORETYPE=Haswell), host x": the BLAS as this process runs it.
std::string machine_description();
// Draws one ImGui frame of `width` × `height` off-screen with `draw` and
// writes it to `path` (atomically).
void write_figure(const std::string& path, int width, int height,
                  const std::function<void()>& draw);

}  // namespace rodcarry
