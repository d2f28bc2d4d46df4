// --publish yarp:/PORT: the detections of every frame as a YARP Bottle on an output port.
#include <cgpip/dataset.hpp>
#include <icv/hw/yarp/name_server.hpp>
#include <icv/hw/yarp/port.hpp>

#include "icv/pipeline/sinks.hpp"

namespace icv {
namespace {

namespace y = hw::yarp;

class YarpPublishSink final : public Sink {
 public:
  YarpPublishSink(const YarpPublishOptions& options, std::vector<std::string> names)
      : names_(std::move(names)) {
    const std::string what = options.label + " yarp:" + options.port;
    if (options.yarp_version != 3 && options.yarp_version != 4) {
      throw icv::InputError(what + ": YARP version " + std::to_string(options.yarp_version) + " (3 or 4)");
    }
    tags_ = options.yarp_version == 4 ? y::TagSet::yarp4() : y::TagSet::yarp3();
    y::PortOptions po;
    po.name = options.port;
    po.log = options.log;
    try {
      po.server = y::find_name_server(options.server).address;
      port_ = std::make_unique<y::Port>(po);
    } catch (const std::exception& e) {
      throw icv::InputError(what + ": " + e.what());
    }
    if (options.log) options.log(what + ": publishing at " + port_->address().text());
  }

  std::string name() const override { return "publish"; }

  // Encoded in the parallel section; write() only hands the bytes to the port's readers.
  std::any prepare(const FrameData& frame) override {
    y::Bytes message;
    y::append_bottle_message(message, detections_yarp_bottle(frame, names_),
                             y::Envelope{frame.index, frame.timestamp}, tags_);
    return message;
  }

  void write(const FrameData& /*frame*/, const std::any& prepared) override {
    port_->write(std::any_cast<const y::Bytes&>(prepared));
  }

 private:
  std::vector<std::string> names_;
  y::TagSet tags_;
  std::unique_ptr<y::Port> port_;
};

}  // namespace

y::Bottle detections_yarp_bottle(const FrameData& frame, const std::vector<std::string>& filter_names) {
  // The same Bottle as the recording's text (one builder for both), read back; a name such as
  // "42" would read back as a number, so names are put back as strings.
  y::Bottle b = y::parse_text(detections_bottle(frame, filter_names));
  for (std::size_t f = 0; f < b.size() && f < filter_names.size(); ++f) {
    b[f].as_list()[0].as_list()[1] = y::Value::string(filter_names[f]);
  }
  return b;
}

std::unique_ptr<Sink> make_yarp_publish_sink(const YarpPublishOptions& options,
                                             std::vector<std::string> filter_names) {
  return std::make_unique<YarpPublishSink>(options, std::move(filter_names));
}

}  // namespace icv
