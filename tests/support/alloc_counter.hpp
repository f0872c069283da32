#pragma once
// Heap-allocation counting for the no-allocation tests. Linking pingpose_test_alloc replaces the
// global operator new and delete of the whole test binary (malloc/free underneath); they count
// only between startCountingAllocations() and stopCountingAllocations(), on every thread.

namespace pingpose::test {

// Resets the count to 0 and starts counting.
void startCountingAllocations();
// Stops counting; returns the operator new calls (any size, alignment or array form) since the
// start.
long stopCountingAllocations();

}  // namespace pingpose::test
