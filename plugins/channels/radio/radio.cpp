// radio: a message gets through as a radio link budget says. For a sender and a receiver d
// metres apart (their states x and y):
//
//   path loss    PL(d) = reference_loss + 10 exponent log10(max(d, reference_distance) / reference_distance) + X
//                (dB; X ~ Normal(0, shadowing) dB, log-normal shadowing, drawn per message and link)
//   received     P = tx_power - PL(d) - A                                (dBm; the receiver's RSSI)
//                (A: the attenuation in dB the stages before this one added, e.g. line_of_sight
//                with wall_loss: 10 dB per wall crossed; 0 without such stages)
//   SNR          P - noise_floor                                          (dB, as Eb/N0 for bpsk, Es/N0 for qpsk)
//   bit errors   bpsk: BER = Q(sqrt(2 SNR)) = erfc(sqrt(SNR)) / 2;  qpsk (Gray): BER = erfc(sqrt(SNR / 2)) / 2
//   packet       PER = 1 - (1 - BER)^(8 (bytes + overhead)), bytes = the message's serialized size
//
// A message whose received power is below `sensitivity` is dropped ("below sensitivity"),
// else with probability PER ("packet error"). What gets through carries P as its RSSI
// (Message<T>::rssi). Agents that have no position pass unhindered, with no RSSI.
//
// Parameters (defaults: a 2.4 GHz low-power radio indoors):
//   tx_power            0     transmit power, dBm
//   reference_loss      40    path loss at the reference distance, dB
//   reference_distance  1     m (> 0); closer than this counts as this close
//   exponent            2.7   path-loss exponent (2 free space, 2.7-3.5 indoors)
//   shadowing           4     standard deviation of the log-normal shadowing, dB (>= 0)
//   noise_floor         -95   noise power at the receiver, dBm
//   sensitivity         -100  dBm; received power below it is never decoded (-1000: no cut-off)
//   modulation          bpsk  bpsk or qpsk
//   overhead            16    bytes the radio adds to each message (headers, CRC)
//
// Example: COMMUNICATION: [{plugin: radio, exponent: 3, shadowing: 6}]
//          COMMUNICATION: [{plugin: line_of_sight, wall_loss: 10}, {plugin: radio}]   # walls weaken
//
// Every parameter can change during a run (a `schedule` stage's `set`).
//
// Reproducibility: two uniform draws per message and link (one for the shadowing, by the
// normal quantile, one for the error) from ascari::LinkRandom with this stage's seed.
#include <ascari/filter_module.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <string>

namespace {

enum class Modulation { bpsk, qpsk };

// The standard normal quantile at p in (0, 1): Wichura's algorithm AS 241 (PPND16, Applied
// Statistics 37(3), 1988), accurate to about 1e-16. Within 0.425 of 1/2 (85% of the draws) a
// rational function, without a call to libm: one draw for the shadowing and no logarithm or
// cosine, where Box-Muller takes two draws and three calls.
double normal_quantile(double p) {
  const double q = p - 0.5;
  if (std::abs(q) <= 0.425) {
    const double r = 0.180625 - q * q;
    return q *
           (((((((r * 2509.0809287301226727 + 33430.575583588128105) * r + 67265.770927008700853) * r + 45921.953931549871457) * r +
               13731.693765509461125) * r + 1971.5909503065514427) * r + 133.14166789178437745) * r + 3.387132872796366608) /
           (((((((r * 5226.495278852854561 + 28729.085735721942674) * r + 39307.89580009271061) * r + 21213.794301586595867) * r +
               5394.1960214247511077) * r + 687.1870074920579083) * r + 42.313330701600911252) * r + 1.0);
  }
  double r = std::sqrt(-std::log(q < 0 ? p : 1.0 - p));
  double z = 0;
  if (r <= 5.0) {
    r -= 1.6;
    z = (((((((r * 7.7454501427834140764e-4 + 0.0227238449892691845833) * r + 0.24178072517745061177) * r + 1.27045825245236838258) * r +
           3.64784832476320460504) * r + 5.7694972214606914055) * r + 4.6303378461565452959) * r + 1.42343711074968357734) /
        (((((((r * 1.05075007164441684324e-9 + 5.475938084995344946e-4) * r + 0.0151986665636164571966) * r + 0.14810397642748007459) * r +
           0.68976733498510000455) * r + 1.6763848301838038494) * r + 2.05319162663775882187) * r + 1.0);
  } else {
    r -= 5.0;
    z = (((((((r * 2.01033439929228813265e-7 + 2.71155556874348757815e-5) * r + 0.0012426609473880784386) * r + 0.026532189526576123093) * r +
           0.29656057182850489123) * r + 1.7848265399172913358) * r + 5.4637849111641143699) * r + 6.6579046435011037772) /
        (((((((r * 2.04426310338993978564e-15 + 1.4215117583164458887e-7) * r + 1.8463183175100546818e-5) * r + 7.868691311456132591e-4) * r +
           0.0148753612908506148525) * r + 0.13692988092273580531) * r + 0.59983220655588793769) * r + 1.0);
  }
  return q < 0 ? -z : z;
}

struct RadioParameters {
  double tx_power = 0;
  double reference_loss = 40;
  double reference_distance = 1;
  double exponent = 2.7;
  double shadowing = 4;
  double noise_floor = -95;
  double sensitivity = -100;
  Modulation modulation = Modulation::bpsk;
  double overhead = 16;
};

class Radio : public ascari::FilterModule {
public:
  static ascari::PluginDescription describe() {
    const RadioParameters d;
    using ascari::Value;
    return {"radio",
            "1.1",
            "Log-distance path loss with log-normal shadowing, less the attenuation of the stages before it (line_of_sight's "
            "wall_loss), received power -> SNR -> bit error rate (BPSK or QPSK) -> packet error rate from the message's "
            "serialized size; an optional sensitivity cut-off. Sets the receiver's RSSI.",
            {{"tx_power", Value::format_number(d.tx_power), "transmit power (dBm)"},
             {"reference_loss", Value::format_number(d.reference_loss), "path loss at the reference distance (dB)"},
             {"reference_distance", Value::format_number(d.reference_distance), "reference distance (m, > 0)"},
             {"exponent", Value::format_number(d.exponent), "path-loss exponent (2: free space; 2.7-3.5: indoors)"},
             {"shadowing", Value::format_number(d.shadowing), "standard deviation of the log-normal shadowing (dB, >= 0)"},
             {"noise_floor", Value::format_number(d.noise_floor), "noise power at the receiver (dBm)"},
             {"sensitivity", Value::format_number(d.sensitivity), "received power below which nothing is decoded (dBm)"},
             {"modulation", "bpsk", "bpsk or qpsk (Gray coded)"},
             {"overhead", Value::format_number(d.overhead), "bytes the radio adds to each message"}}};
  }

  void init(const ascari::ChannelSetup& setup) override {
    change(setup.parameters);
    random_ = ascari::LinkRandom(setup.seed);
  }
  // Takes the parameters given over the current ones (the defaults, from init()), all or
  // none: a bad value fails and leaves the stage as it was.
  void change(const ascari::Parameters& changed) override {
    constexpr double any = 1e6;  // dB and dBm values beyond any radio
    RadioParameters r = parameters_;
    r.tx_power = changed.number_in("tx_power", r.tx_power, -any, any);
    r.reference_loss = changed.number_in("reference_loss", r.reference_loss, -any, any);
    r.reference_distance = changed.number_in("reference_distance", r.reference_distance, 1e-9, any);
    r.exponent = changed.number_in("exponent", r.exponent, 0, 100);
    r.shadowing = changed.number_in("shadowing", r.shadowing, 0, 1000);
    r.noise_floor = changed.number_in("noise_floor", r.noise_floor, -any, any);
    r.sensitivity = changed.number_in("sensitivity", r.sensitivity, -any, any);
    r.overhead = changed.number_in("overhead", r.overhead, 0, 1e9);
    if (const ascari::Value* v = changed.find("modulation")) {
      const std::string m = v->is_scalar() ? v->as_string() : std::string();
      if (m == "bpsk") {
        r.modulation = Modulation::bpsk;
      } else if (m == "qpsk") {
        r.modulation = Modulation::qpsk;
      } else {
        v->fail("modulation must be bpsk or qpsk, got " + (v->is_scalar() ? "'" + m + "'" : std::string("a list or map")));
      }
    }
    parameters_ = r;
    find_clean_snrs();
    tabulate_bit_errors();
  }

  // Only the positions: which links pass depends on each message's draw and size.
  void updateFilter(const ascari::AgentStates& states, ascari::FilterTable&) override { positions_ = states.positions; }

  // LinkRandom keeps nothing between draws, and the parameters are only read.
  bool concurrent_senders() const override { return true; }
  void forward(const ascari::MessageInfo& message, ascari::AgentId receiver, ascari::Verdict& verdict) override {
    const auto [u1, u2] = random_.uniforms<2>(message, receiver);
    if (message.sender >= positions_.size() || receiver >= positions_.size()) return;
    const ascari::Position &s = positions_[message.sender], &r = positions_[receiver];
    // Squared: positions in metres neither overflow nor underflow, and the logarithm needs no root.
    const double dx = r.x - s.x, dy = r.y - s.y, d2 = dx * dx + dy * dy;
    if (!std::isfinite(d2)) return;
    // A draw of 0 as the smallest above it: the quantile of 0 is -infinity.
    const double shadow = parameters_.shadowing * normal_quantile(std::max(u1, 0x1.0p-53));
    const double power = received_power(d2) - shadow - verdict.attenuation();
    verdict.set_rssi(power);
    if (power < parameters_.sensitivity) {
      verdict.drop("below sensitivity");
      return;
    }
    const double snr_db = power - parameters_.noise_floor;
    const std::size_t bytes = message.bytes.size();
    // Above the clean SNR the packet error rate is below 2^-53 and u2, a multiple of 2^-53,
    // is below it only when it is 0: then the rate need not be computed.
    if (snr_db >= clean_snr_db_[static_cast<std::size_t>(std::bit_width(bytes))] && u2 != 0) return;
    if (packet_error(snr_db, bytes, u2)) verdict.drop("packet error");
  }

private:
  // At distance sqrt(d2).
  double received_power(double d2) const {
    const RadioParameters& r = parameters_;
    const double d0_squared = r.reference_distance * r.reference_distance;
    return r.tx_power - r.reference_loss - 5.0 * r.exponent * std::log10(std::max(d2, d0_squared) / d0_squared);
  }
  double bit_error_rate(double snr_db) const {
    const double snr = std::pow(10.0, snr_db / 10.0);
    return 0.5 * std::erfc(std::sqrt(parameters_.modulation == Modulation::bpsk ? snr : snr / 2.0));
  }
  double bits(std::size_t bytes) const { return 8.0 * (static_cast<double>(bytes) + parameters_.overhead); }
  double packet_error_rate(double snr_db, std::size_t bytes) const {
    return -std::expm1(bits(bytes) * std::log1p(-bit_error_rate(snr_db)));  // 1 - (1 - ber)^bits, accurate for tiny ber
  }
  // Whether draw u makes a packet error: u < packet_error_rate(snr_db, bytes), always the same
  // answer, mostly without computing the rate. u < 1 - (1 - ber)^bits exactly when log1p(-u) >
  // bits log1p(-ber), and log1p(-ber) rises with the SNR: between two points of the table it
  // lies between theirs. Only a draw within a relative 1e-9 of that bracket's ends (far more
  // than the few ulps by which the computed functions stray from monotone) is computed in full.
  bool packet_error(double snr_db, std::size_t bytes, double u) const {
    const double at = (snr_db - table_low_db) / table_step_db;
    if (at >= 0 && at < static_cast<double>(log_pass_per_bit_.size() - 1)) {
      const auto i = static_cast<std::size_t>(at);
      const double log_pass = std::log1p(-u), b = bits(bytes);
      const double lowest = b * log_pass_per_bit_[i], highest = b * log_pass_per_bit_[i + 1];  // both <= 0
      constexpr double margin = 1e-9;
      if (log_pass > highest * (1 - margin)) return true;
      if (log_pass < lowest * (1 + margin)) return false;
    }
    return u < packet_error_rate(snr_db, bytes);
  }
  void tabulate_bit_errors() {
    for (std::size_t i = 0; i < log_pass_per_bit_.size(); ++i)
      log_pass_per_bit_[i] = std::log1p(-bit_error_rate(table_low_db + table_step_db * static_cast<double>(i)));
  }
  // clean_snr_db_[k]: an SNR (dB) above which every message of fewer than 2^k bytes has a
  // packet error rate, as packet_error_rate() computes it, below 2^-53. With b bits (at
  // least 1) and x^2 = snr (bpsk) or snr / 2 (qpsk): PER <= b BER = b erfc(x) / 2 <=
  // b exp(-x^2) / 2, which is 2^-55 at x^2 = ln(b) + 54 ln 2; 0.01 dB more (x^2 0.23% larger,
  // the bound 0.9 times smaller) and the factor 4 to 2^-53 leave room for the few ulps of
  // error of pow, erfc, log1p and expm1.
  void find_clean_snrs() {
    for (std::size_t k = 0; k < clean_snr_db_.size(); ++k) {
      const double largest = std::ldexp(1.0, static_cast<int>(k)) - 1;  // bytes below 2^k
      const double bits = 8.0 * (largest + parameters_.overhead);
      const double x2 = std::log(std::max(bits, 1.0)) + 54 * std::numbers::ln2;
      clean_snr_db_[k] = 10.0 * std::log10(parameters_.modulation == Modulation::bpsk ? x2 : 2 * x2) + 0.01;
    }
  }

  RadioParameters parameters_;
  std::array<double, 65> clean_snr_db_{};  // by std::bit_width(bytes)
  // log1p(-BER) at SNRs from table_low_db up, every table_step_db: -20 to 30 dB, where the
  // rate goes from near 1/2 to 0 (below, the rate is computed in full; above, it is clean).
  static constexpr double table_low_db = -20, table_step_db = 0.05;
  std::array<double, 1001> log_pass_per_bit_{};
  ascari::LinkRandom random_;
  std::span<const ascari::Position> positions_;
};

}  // namespace

ASCARI_PLUGIN(Radio)
