#include "simulated_uno.hpp"

extern "C" {
#include <avr_uart.h>
#include <sim_avr.h>
#include <sim_elf.h>
#include <sim_io.h>
#include <sim_irq.h>
}

#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace {

// simavr's messages go to stderr, errors only: stdout may carry the motor report.
void log_errors(avr_t*, const int level, const char* format, va_list arguments) {
  if (level <= LOG_ERROR) std::vfprintf(stderr, format, arguments);
}

const std::uint32_t clock_hz = 16000000;

// ATmega328P data-space addresses (datasheet, "Register Summary": I/O address + 0x20).
const std::uint16_t ddr_of_port[3] = {0x24, 0x27, 0x2A};   // DDRB, DDRC, DDRD
const std::uint16_t port_of_port[3] = {0x25, 0x28, 0x2B};  // PORTB, PORTC, PORTD
const std::uint16_t ucsr0a = 0xC0, ubrr0l = 0xC4, ubrr0h = 0xC5;
const std::uint8_t u2x0 = 1 << 1;

// The Uno's PWM pins: the timer control register, its COMnx1 bit, and the compare register.
struct PwmPin {
  int pin;
  std::uint16_t control;
  std::uint8_t connected;
  std::uint16_t compare;
};
const PwmPin pwm_pins[] = {
    {6, 0x44, 1 << 7, 0x47},   // OC0A: TCCR0A, COM0A1, OCR0A
    {5, 0x44, 1 << 5, 0x48},   // OC0B: TCCR0A, COM0B1, OCR0B
    {9, 0x80, 1 << 7, 0x88},   // OC1A: TCCR1A, COM1A1, OCR1AL
    {10, 0x80, 1 << 5, 0x8A},  // OC1B: TCCR1A, COM1B1, OCR1BL
    {11, 0xB0, 1 << 7, 0xB3},  // OC2A: TCCR2A, COM2A1, OCR2A
    {3, 0xB0, 1 << 5, 0xB4},   // OC2B: TCCR2A, COM2B1, OCR2B
};

}  // namespace

SimulatedUno::SimulatedUno(const std::string& elf) {
  avr_global_logger_set(log_errors);
  elf_firmware_t firmware;
  std::memset(&firmware, 0, sizeof firmware);
  if (elf_read_firmware(elf.c_str(), &firmware) != 0) throw std::runtime_error("cannot read the firmware " + elf);
  avr_ = avr_make_mcu_by_name("atmega328p");
  if (!avr_) throw std::runtime_error("this simavr has no atmega328p");
  avr_init(avr_);
  avr_->log = LOG_ERROR;
  firmware.frequency = clock_hz;
  avr_load_firmware(avr_, &firmware);
  avr_->frequency = clock_hz;

  // Raw bytes, not simavr's line printing and its usleep() when the firmware polls the UART.
  std::uint32_t flags = 0;
  avr_ioctl(avr_, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
  flags &= ~(AVR_UART_FLAG_STDIO | AVR_UART_FLAG_POLL_SLEEP);
  avr_ioctl(avr_, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
  uart_input_ = avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT), on_sent, this);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON), on_xon, this);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF), on_xoff, this);
}

SimulatedUno::~SimulatedUno() {
  if (avr_) avr_terminate(avr_);
}

double SimulatedUno::time() const { return static_cast<double>(avr_->cycle) / clock_hz; }

void SimulatedUno::run_until(double t) {
  const auto until = static_cast<avr_cycle_count_t>(t * clock_hz);
  while (avr_->cycle < until) {
    feed();
    const int state = avr_run(avr_);
    if (state == cpu_Done || state == cpu_Crashed)
      throw std::runtime_error("the firmware stopped at " + std::to_string(time()) + " s (" +
                               (state == cpu_Crashed ? "crashed" : "done") + ")");
  }
  feed();
}

void SimulatedUno::feed() {
  while (!full_ && !input_.empty()) {
    const std::uint8_t byte = input_.front();
    input_.pop_front();
    ++received_;
    avr_raise_irq(uart_input_, byte);  // may raise XOFF, which stops this loop
  }
}

std::vector<std::uint8_t> SimulatedUno::take_sent() {
  std::vector<std::uint8_t> bytes;
  bytes.swap(sent_);
  return bytes;
}

double SimulatedUno::baud() const {
  const unsigned ubrr = avr_->data[ubrr0l] | ((avr_->data[ubrr0h] & 0x0F) << 8);
  return static_cast<double>(clock_hz) / ((avr_->data[ucsr0a] & u2x0 ? 8 : 16) * (ubrr + 1));
}

bool SimulatedUno::high(int pin) const {
  const int port = pin < 8 ? 2 : pin < 14 ? 0 : 1;  // D0-7 on PORTD, D8-13 on PORTB, A0-5 on PORTC
  const std::uint8_t bit = 1 << (pin < 8 ? pin : pin < 14 ? pin - 8 : pin - 14);
  return (avr_->data[ddr_of_port[port]] & bit) && (avr_->data[port_of_port[port]] & bit);
}

std::uint8_t SimulatedUno::duty(int pin) const {
  for (const PwmPin& p : pwm_pins)
    if (p.pin == pin && (avr_->data[p.control] & p.connected)) return avr_->data[p.compare];
  return high(pin) ? 255 : 0;
}

void SimulatedUno::on_sent(avr_irq_t*, std::uint32_t value, void* self) {
  static_cast<SimulatedUno*>(self)->sent_.push_back(static_cast<std::uint8_t>(value));
}

void SimulatedUno::on_xon(avr_irq_t*, std::uint32_t, void* self) { static_cast<SimulatedUno*>(self)->full_ = false; }

void SimulatedUno::on_xoff(avr_irq_t*, std::uint32_t value, void* self) {
  static_cast<SimulatedUno*>(self)->full_ = value != 0;
}
