// Linked with every object of sinew_evolution and sinew_run and without
// ZeroMQ (master/CMakeLists.txt): if this program builds, the evolutionary
// code and the run loop make no call into a socket library or the transport.
// Running it prints what it proves.

#include <cstdio>

int main() {
  std::puts("sinew_evolution and sinew_run link without ZeroMQ or the Dispatcher");
  return 0;
}
