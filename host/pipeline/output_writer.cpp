// OutputWriter: writeOutputs of one frame on its own thread while the caller computes the next.
#include <utility>

#include "msstereo/outputs.hpp"

namespace msstereo {

OutputWriter::~OutputWriter() {
  // A frame still in flight is finished (its files complete); its error, if any, has nowhere
  // to go from a destructor.
  if (pending_.valid()) pending_.wait();
}

void OutputWriter::wait() {
  if (pending_.valid()) pending_.get();
}

void OutputWriter::submit(std::string dir, PipelineResult result, StereoGeometry geometry,
                          int max_disparity, std::string report_json) {
  wait();
  pending_ = std::async(std::launch::async,
                        [dir = std::move(dir), result = std::move(result), geometry, max_disparity,
                         report = std::move(report_json), selected = selected_] {
                          writeOutputs(dir, result, geometry, max_disparity, report, {}, selected);
                        });
}

}  // namespace msstereo
