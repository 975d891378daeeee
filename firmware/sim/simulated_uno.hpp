// An Arduino Uno in simavr: an ATmega328P at 16 MHz running a firmware .elf, its UART bytes in
// and out, and its pins read the way the Uno's headers number them. Simulated time follows the
// CPU's cycles; pacing it to the wall clock is the caller's business.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

struct avr_t;
struct avr_irq_t;

class SimulatedUno {
public:
  // Loads the firmware; throws std::runtime_error naming the file when it cannot.
  explicit SimulatedUno(const std::string& elf);
  ~SimulatedUno();
  SimulatedUno(const SimulatedUno&) = delete;
  SimulatedUno& operator=(const SimulatedUno&) = delete;

  // Simulated seconds since reset.
  double time() const;
  // Runs the CPU until time() reaches t; throws std::runtime_error if the firmware crashes.
  void run_until(double t);

  // Bytes for the UART's receiver, handed over as fast as its buffer takes them.
  void receive(std::uint8_t byte) { input_.push_back(byte); }
  std::size_t waiting() const { return input_.size(); }
  // Bytes the firmware has sent since the last call.
  std::vector<std::uint8_t> take_sent();
  // Bytes handed to the UART so far.
  std::uint64_t received() const { return received_; }
  // The UART's rate as the firmware set it (UBRR0, U2X0).
  double baud() const;

  // An Uno digital pin (0..19) driven high.
  bool high(int pin) const;
  // analogWrite()'s duty on a PWM pin (3, 5, 6, 9, 10, 11): the compare register while the timer
  // drives the pin, else 0 or 255 by the pin's level (analogWrite(0) and (255) just set it).
  std::uint8_t duty(int pin) const;

private:
  static void on_sent(avr_irq_t*, std::uint32_t value, void* self);
  static void on_xon(avr_irq_t*, std::uint32_t value, void* self);
  static void on_xoff(avr_irq_t*, std::uint32_t value, void* self);
  void feed();

  avr_t* avr_ = nullptr;
  avr_irq_t* uart_input_ = nullptr;
  std::deque<std::uint8_t> input_;
  std::vector<std::uint8_t> sent_;
  std::uint64_t received_ = 0;
  bool full_ = false;  // the UART's receive buffer is full (XOFF)
};
