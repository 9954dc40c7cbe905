#include "drivecal/tncserver/virtual_control.hpp"

#include "drivecal/core/error.hpp"
#include "drivecal/tncserver/scope_channels.hpp"
#include "drivecal/tncserver/tool_table.hpp"

namespace drivecal::tncserver {

std::string_view to_string(ProgramRunState state) noexcept {
  switch (state) {
    case ProgramRunState::kIdle:
      return "idle";
    case ProgramRunState::kRunning:
      return "running";
    case ProgramRunState::kStopped:
      return "stopped";
    case ProgramRunState::kFinished:
      return "finished";
    case ProgramRunState::kError:
      return "error";
  }
  return "idle";
}

void MachineLink::set_up_job(const sim::CuttingJob&) {
  throw InputError("this machine has no cutting process", "job");
}
void MachineLink::clear_job() { throw InputError("this machine has no cutting process", "job"); }
void MachineLink::add_cutting_event(const sim::CuttingEvent&) {
  throw InputError("this machine has no cutting process", "event");
}
std::string MachineLink::job_status() const { return "none"; }

void HammerRequest::validate() const {
  if (axis < 0 || axis > 2) throw InputError("must be X, Y or Z", "hammer.axis");
  if (count < 1 || count > 1000) throw InputError("must be 1..1000", "hammer.count");
  if (!(interval_s >= 0.05 && interval_s <= 3600.0)) {
    throw InputError("must be 0.05..3600 s", "hammer.interval_s");
  }
  if (peak_force_N && !(*peak_force_N > 0.0 && *peak_force_N <= 1.0e5)) {
    throw InputError("must be in (0, 1e5] N", "hammer.peak_N");
  }
}

lsv2::SystemParameters itnc_system_parameters() {
  lsv2::SystemParameters p;
  p.markers_start = 0;
  p.number_of_markers = 10000;
  p.inputs_start = 10240;
  p.number_of_inputs = 256;
  p.outputs_start = 10752;
  p.number_of_outputs = 256;
  p.counters_start = 11264;
  p.number_of_counters = 48;
  p.timers_start = 11520;
  p.number_of_timers = 128;
  p.words_start = 12288;
  p.number_of_words = 8192;  // 16384 bytes: B0..B16383, W0..W16382, D0..D16380
  p.strings_start = 28672;
  p.number_of_strings = 100;
  p.max_string_length = 128;
  p.input_words_start = 41472;
  p.number_of_input_words = 128;
  p.output_words_start = 41728;
  p.number_of_output_words = 128;
  p.lsv2_version = 1;
  p.lsv2_version_flags = 0;
  p.max_block_length = 4096;
  p.bin_version = 3;
  p.bin_revision = 4;
  p.iso_version = 2;
  p.iso_revision = 0;
  p.hardware_version = 0x530;
  p.lsv2_version_flags_ex = 0;
  p.max_trace_line = 0;
  p.number_of_scope_channels = static_cast<std::uint16_t>(scope_channels().size());
  p.password_encryption_key = 0;
  p.extra_120 = 0;
  return p;
}

namespace {

constexpr const char* kMdiProgram =
    "0 BEGIN PGM $MDI MM\n"
    "1 END PGM $MDI MM\n";

constexpr const char* kDemoProgram =
    "%DEMO G71 *\n"
    "N10 G90 G17 *\n"
    "N20 T1 M6 *\n"
    "N30 S2000 M3 *\n"
    "N40 G00 X0 Y0 Z50 *\n"
    "N50 G01 Z5 F3000 *\n"
    "N60 G01 X100 F2000 *\n"
    "N70 G01 Y80 *\n"
    "N80 G03 X60 Y120 I-40 J0 *\n"
    "N90 G01 X0 *\n"
    "N100 G01 Y0 *\n"
    "N110 G00 Z50 *\n"
    "N120 M5 *\n"
    "N130 M30 *\n"
    "N99999 %DEMO G71 *\n";

constexpr const char* kSweepXProgram =
    "%SWEEPX G71 *\n"
    "N10 G90 G17 *\n"
    "N20 G00 X-100 Y0 Z0 *\n"
    "N30 G01 X100 F500 *\n"
    "N40 G01 X-100 *\n"
    "N50 G01 X100 F2000 *\n"
    "N60 G01 X-100 *\n"
    "N70 G01 X100 F8000 *\n"
    "N80 G01 X-100 *\n"
    "N90 G00 X0 *\n"
    "N100 M30 *\n"
    "N99999 %SWEEPX G71 *\n";

constexpr const char* kHolesProgram =
    "0 BEGIN PGM HOLES MM\n"
    "1 BLK FORM 0.1 Z X+0 Y+0 Z-20\n"
    "2 BLK FORM 0.2 X+100 Y+100 Z+0\n"
    "3 TOOL CALL 3 Z S3000\n"
    "4 L Z+50 R0 FMAX M3\n"
    "5 L X+20 Y+20 R0 FMAX\n"
    "6 L Z+2 R0 FMAX\n"
    "7 L Z-15 R0 F200\n"
    "8 L Z+50 R0 FMAX M5\n"
    "9 END PGM HOLES MM\n";

void write_or_throw(FileSystem& fs, const std::string& path, const std::string& content) {
  if (Refusal r = fs.write_file(path, content, true)) {
    throw IoError("cannot create the default file", path);
  }
}

}  // namespace

void install_default_files(FileSystem& files) {
  write_or_throw(files, "TNC:\\$MDI.H", kMdiProgram);
  write_or_throw(files, "TNC:\\TOOL.T", default_tool_table());
  if (!files.exists("TNC:\\nc_prog")) {
    if (files.make_directory("TNC:\\nc_prog")) {
      throw IoError("cannot create the default directory", "TNC:\\nc_prog");
    }
  }
  write_or_throw(files, "TNC:\\nc_prog\\DEMO.I", kDemoProgram);
  write_or_throw(files, "TNC:\\nc_prog\\SWEEPX.I", kSweepXProgram);
  write_or_throw(files, "TNC:\\nc_prog\\HOLES.H", kHolesProgram);
}

VirtualControl::VirtualControl(ControlIdentity identity, FileSystem& files, OemPlc& plc,
                               MachineParameters& parameters, MachineLink& machine)
    : identity_(std::move(identity)),
      system_(plc.memory().layout()),
      files_(files),
      plc_(plc),
      parameters_(parameters),
      machine_(machine) {}

bool VirtualControl::file_in_use(const std::string& path) const {
  const ControlSnapshot s = machine_.snapshot();
  return s.state == ProgramRunState::kRunning && !s.program_path.empty() &&
         FileSystem::same_path(s.program_path, path);
}

}  // namespace drivecal::tncserver
