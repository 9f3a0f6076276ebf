// Linked with every object of the folders below dispatch/ and without
// ZeroMQ (master/CMakeLists.txt): if this program builds, the evolutionary
// code and the run loop make no call into a socket library or the transport.
// Running it prints what it proves.

#include <cstdio>

int main() {
  std::puts(
      "stats, pool, evolution, run, study, analysis and report link without ZeroMQ or the "
      "transport");
  return 0;
}
