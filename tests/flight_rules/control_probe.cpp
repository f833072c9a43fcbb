// Compiles under the flight rules: proves the probes below fail for the
// construct they contain, not for the way they are built.
#include <Eigen/Core>

int main() {
  Eigen::Matrix3f m = Eigen::Matrix3f::Identity();
  return static_cast<int>(m.trace()) - 3;
}
