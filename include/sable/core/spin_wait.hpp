// One turn of a thread's wait for another: a pause instruction for the first `patience` turns,
// then a yield of the core (the awaited thread may need this very core).
#pragma once

namespace sable {

void spin_or_yield(int& spins, int patience);

}  // namespace sable
