#include "sinew/master/pool/TaskPool.hpp"

#include <algorithm>

namespace sinew::master {

std::vector<v1::Result> TaskPool::evaluate(std::span<const v1::Task> tasks) {
  const BatchId batch = submit({tasks.begin(), tasks.end()}, 0);
  for (;;) {
    const std::vector<BatchId> done = wait(std::chrono::milliseconds(100));
    if (std::find(done.begin(), done.end(), batch) != done.end()) {
      last_sources_ = sources(batch);
      return take(batch);
    }
  }
}

}  // namespace sinew::master
