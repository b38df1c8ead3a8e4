// The client's recording readers (clients/io): tables with sniffed
// delimiters, Xsens exports and phone CSVs. Bad text must raise InputError
// (naming the source), never crash. First byte: the format.
#include <cstdint>
#include <string_view>

#include "clients/io/input_error.h"
#include "clients/io/recording_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  using balance::clients::InputFormat;
  constexpr InputFormat kFormats[] = {InputFormat::kAuto, InputFormat::kTable,
                                      InputFormat::kXsens, InputFormat::kPhone};
  balance::clients::RecordingReadOptions options;
  options.format = kFormats[data[0] % 4];
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    (void)balance::clients::ParseRecordingText(text, "fuzz.csv", options);
  } catch (const balance::clients::InputError&) {
  }
  return 0;
}
