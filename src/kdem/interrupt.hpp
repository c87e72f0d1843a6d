#pragma once
// Ctrl-C (SIGINT) and SIGTERM during a long run: the handler only raises a flag, and the run loop
// stops where it can (a hopper run: at the end of the current sampling interval, after writing a
// checkpoint) and writes a valid output marked incomplete.
namespace kdem {

// Installs the handler for the lifetime of the guard and restores the previous one afterwards.
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
};

bool interrupt_requested();
// For tests: behave as if the user pressed Ctrl-C.
void request_interrupt();
void clear_interrupt();

}  // namespace kdem
