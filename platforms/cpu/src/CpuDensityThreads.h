#ifndef OPENMM_CPU_DENSITY_THREADS_H_
#define OPENMM_CPU_DENSITY_THREADS_H_

/* Running work on the CPU platform's thread pool.
 *
 * A visit of the pool (execute + waitForThreads) wakes its threads through condition variables:
 * measured at 70-90 microseconds on the 2-core virtual machines this project is developed on,
 * a large share of a step for a few thousand particles.  So an evaluation visits the pool once
 * for all its phases, and the threads meet between phases at a SpinBarrier (about a microsecond). */

#include "openmm/internal/ThreadPool.h"
#include <atomic>
#include <functional>
#include <thread>

namespace DensityPlugin {

/** Run body(thread) on every thread of the pool (on the calling thread if there is just one). */
inline void runOnThreads(OpenMM::ThreadPool& threads, const std::function<void(int)>& body) {
    if (threads.getNumThreads() == 1) {
        body(0);
        return;
    }
    threads.execute([&](OpenMM::ThreadPool& pool, int thread) { body(thread); });
    threads.waitForThreads();
}

/**
 * A barrier for the threads of one pool visit: wait() returns when all count threads have
 * called it.  It spins (yielding after a while, so that an oversubscribed machine still makes
 * progress) instead of sleeping: the phases it separates last microseconds to milliseconds.
 * Reusable: the generation counter tells one round from the next.
 */
class SpinBarrier {
public:
    explicit SpinBarrier(int count) : count(count) {
    }
    void wait() {
        if (count == 1)
            return;
        const int round = generation.load(std::memory_order_acquire);
        if (arrived.fetch_add(1, std::memory_order_acq_rel) == count - 1) {
            arrived.store(0, std::memory_order_relaxed);
            generation.store(round + 1, std::memory_order_release);
            return;
        }
        for (int spins = 0; generation.load(std::memory_order_acquire) == round; spins++)
            if (spins > 4000)
                std::this_thread::yield();
    }
private:
    const int count;
    std::atomic<int> arrived{0}, generation{0};
};

} // namespace DensityPlugin

#endif
