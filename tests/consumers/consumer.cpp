// A downstream program: uses the installed (or added) pedtrack through its umbrella header and
// checks one predict/update against the closed form. Exit code 0 on success.
#include <cmath>
#include <cstdio>
#include <pedtrack/pedtrack.hpp>

int main() {
  using namespace pedtrack;
  StateGaussian prior;
  prior.mean << 1.0, 2.0, 3.0, 4.0;
  const auto predicted = predict<kStateDim>(prior, cv_transition(0.5), cv_process_noise(1.0, 0.5));
  // x = x + vx dt
  if (std::abs(predicted.mean(state::kX) - 2.0) > 1e-12) return 1;
  if (std::abs(predicted.mean(state::kY) - 5.0) > 1e-12) return 1;
  std::printf("pedtrack %s consumer ok\n", PEDTRACK_VERSION);
  return 0;
}
