// Must abort when run: a dynamic-size Eigen matrix allocates on the heap, and
// flight targets define EIGEN_NO_MALLOC, which turns that into an assertion.
#include <Eigen/Core>

int main() {
  Eigen::MatrixXf m(16, 16);
  m.setOnes();
  return static_cast<int>(m.sum()) == 256 ? 0 : 1;
}
