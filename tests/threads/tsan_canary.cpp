// A deliberate data race between TBB tasks: under the `tsan` preset ThreadSanitizer must report
// it, which shows that TSan sees through TBB's task hand-over (tests/threads/CMakeLists.txt).
#include <tbb/parallel_for.h>

#include <chrono>
#include <cstdio>
#include <thread>

long total = 0;  // written by every task without synchronisation

int main() {
  tbb::parallel_for(
      0, 64,
      [](int i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));  // lets the tasks overlap
        total = total + i;
      },
      tbb::simple_partitioner());
  std::printf("%ld\n", total);
}
