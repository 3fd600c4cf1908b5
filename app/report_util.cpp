#include "app/report_util.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "core/learn/dqn.h"
#include "ui/offscreen.h"

namespace rodcarry {

std::string fixed(double v, int decimals) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

std::string machine_description() {
  std::string cpu = "unknown CPU";
  std::ifstream in("/proc/cpuinfo");
  for (std::string l; std::getline(in, l);)
    if (l.rfind("model name", 0) == 0) {
      cpu = l.substr(l.find(':') + 2);
      break;
    }
  long mem_kb = 0;
  std::ifstream mi("/proc/meminfo");
  for (std::string l; std::getline(mi, l);)
    if (l.rfind("MemTotal:", 0) == 0) mem_kb = std::atol(l.c_str() + 9);
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  return cpu + ", " + std::to_string(std::thread::hardware_concurrency()) + " cores, " +
         std::to_string(int(std::lround(mem_kb / 1048576.0))) + " GiB RAM, no GPU used, " +
         blas_kernel() + ", host " + host;
}

void write_figure(const std::string& path, int width, int height,
                  const std::function<void()>& draw) {
  ui::OffscreenRenderer r(width, height);
  ui::write_png(path, width, height, r.render(draw));
}

}  // namespace rodcarry
