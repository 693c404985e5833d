#pragma once
// Opening an image with the reader its name's extension says, and only that one. OpenImageIO's
// ImageInput::open tries every reader it has when the first fails; under a tight memory limit
// one of them (DICOM's, through DCMTK's dictionary) crashes instead of failing. A name without a
// known extension is still sniffed.
#include <memory>
#include <string>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

namespace prtlight::io::detail {

// Null with `why` set when no reader takes the file.
inline std::unique_ptr<OIIO::ImageInput>
openImageInput(const std::string& name, OIIO::Filesystem::IOProxy* proxy, std::string& why) {
  auto in = OIIO::ImageInput::create(name, /*do_open=*/false, nullptr, proxy);
  if (!in) {
    OIIO::geterror(); // the extension named no reader: sniff, as open does
    in = OIIO::ImageInput::open(name, nullptr, proxy);
    if (!in) why = OIIO::geterror();
    return in;
  }
  // create() keeps the proxy only when it opens the file itself; open() reads through it then.
  if (proxy && !in->set_ioproxy(proxy)) {
    why = "its reader cannot read from memory";
    return nullptr;
  }
  OIIO::ImageSpec spec;
  if (!in->open(name, spec)) {
    why = in->geterror();
    if (why.empty()) why = OIIO::geterror();
    return nullptr;
  }
  return in;
}

} // namespace prtlight::io::detail
