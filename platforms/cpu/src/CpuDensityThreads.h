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
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace DensityPlugin {

/**
 * The threads an evaluation runs on: all of the CPU platform's pool, or, for a system too
 * small to repay the pool's wake-ups, only the calling thread.
 */
class ThreadTeam {
public:
    explicit ThreadTeam(OpenMM::ThreadPool& pool) : pool(pool), size(pool.getNumThreads()) {
    }
    /** How many threads run(): 1 or the pool's. */
    int getSize() const {
        return size;
    }
    int getPoolSize() const {
        return pool.getNumThreads();
    }
    void setSingle(bool single) {
        size = (single ? 1 : pool.getNumThreads());
    }
    /** Run body(thread) for thread = 0 .. getSize() - 1 (on the calling thread if just one). */
    void run(const std::function<void(int)>& body) {
        if (size == 1) {
            body(0);
            return;
        }
        // An exception must not leave a pool thread (that ends the process): the first one
        // is kept and rethrown here, on the calling thread, once every thread is done.
        std::exception_ptr failure;
        std::mutex failureLock;
        pool.execute([&](OpenMM::ThreadPool&, int thread) {
            try {
                body(thread);
            }
            catch (...) {
                std::lock_guard<std::mutex> guard(failureLock);
                if (!failure)
                    failure = std::current_exception();
            }
        });
        pool.waitForThreads();
        if (failure)
            std::rethrow_exception(failure);
    }
private:
    OpenMM::ThreadPool& pool;
    int size;
};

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
