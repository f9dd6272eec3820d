#pragma once
// Peak resident memory of this process, for tools' timing reports and whole-process benchmarks.

namespace molten {

// Linux's VmHWM in MiB; 0 where it is unknown.
double peakMemoryMiB();

}  // namespace molten
