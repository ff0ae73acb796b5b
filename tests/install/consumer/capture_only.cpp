// An outside program using the installed capture core: the flat-ground capture point of the
// exact solver must equal the LIP closed form.
#include <footholds/capture/enumerate.h>
#include <footholds/capture/lip.h>

#include <cmath>
#include <cstdio>

int main() {
  using namespace footholds::capture;
  const State s{0.0, 1.0, 1.0, 0.0};
  const TerrainIndex terrain(Terrain{{{-1.0, 0.0}, {3.0, 0.0}}});
  const auto cp = firstCapturePoint(terrain, s, 0.0, CaptureOptions{});
  const double lip = *lipCapturePointFlat(s, 0.0, kDefaultGravity);
  if (!cp || std::fabs(cp->point.x - lip) > 1e-12) return 1;
  std::printf("capture point %.12f m\n", cp->point.x);
  return 0;
}
