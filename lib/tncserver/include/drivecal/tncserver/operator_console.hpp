#pragma once
// The simulated operator's command language (docs/virtual-tnc.md, "LSV-2 server and operator
// control"): one command per line, one reply line "ok ..." or "error <message>".
//
//   select <path>      selects an uploaded ISO program: "ok selected <path> blocks=<n>"
//   start              cycle start from the first block: "ok started"
//   stop               controlled stop: "ok stopped"
//   hammer <AXIS> [count=N] [interval_s=S] [peak_N=F] [double=0|1] [overload=0|1]
//                      swings the impulse hammer: "ok hammer hits=<n>"
//   panel [feed=F] [spindle=F] [rapid=F]
//                      the override potentiometers (fractions; effective = panel x PLC)
//   status             "ok state=<s> block=<n> t_s=<t> program=<path|-> hits_pending=<n>
//                       feed_override=<f> spindle_override=<f> rapid_override=<f>
//                       mode=<execution mode> errors=<n>"
//   job                "ok job <none | material=... tools=... tool=... engaged=... events=...>"
//   job {JSON}         sets up a cutting job (docs/virtual-tnc.md, "Job JSON"), one line:
//                      "ok job tools=<n> events=<n>"; job file <path> reads it from a file
//   job clear          no cutting any more: "ok job cleared"
//   event <type> [tooth=N] [block=N] [t_s=T] [end_block=N] [end_t_s=T] [stiffness_factor=F]
//         [damping_ratio=Z]
//                      adds a scripted event (tooth_breakage, tip_loss, chatter); without block
//                      and t_s it fires at once: "ok event <type>"
//   quit               "ok bye", then the connection closes
// The OperatorServer runs it on the operator port; it has no I/O itself.

#include <string>
#include <string_view>
#include <vector>

#include "drivecal/tncserver/virtual_control.hpp"

namespace drivecal::tncserver {

class OperatorConsole {
 public:
  explicit OperatorConsole(VirtualControl& control) : control_(control) {}

  // The reply line (without '\n'). Sets `quit` for the quit command.
  std::string execute(std::string_view line, bool& quit);

 private:
  std::string select(std::string_view path);
  std::string hammer(const std::vector<std::string>& words);
  std::string panel(const std::vector<std::string>& words);
  std::string status();
  std::string job(std::string_view argument);
  std::string event(const std::vector<std::string>& words);

  VirtualControl& control_;
};

}  // namespace drivecal::tncserver
