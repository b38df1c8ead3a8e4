// The request message types of balance.v1.BalanceService, from the
// generated descriptor pool (every rpc's input type, plus the cohort item),
// for fuzz targets that pick one by the first input byte.
#pragma once

#include <memory>
#include <vector>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/dynamic_message.h>
#include <google/protobuf/message.h>
#include <google/protobuf/util/field_comparator.h>
#include <google/protobuf/util/message_differencer.h>

#include "balance/v1/balance.pb.h"

namespace balance::fuzz {

inline const std::vector<const google::protobuf::Message*>& RequestPrototypes() {
  static const std::vector<const google::protobuf::Message*> prototypes = [] {
    std::vector<const google::protobuf::Message*> out;
    const auto* service = balance::v1::CohortRequest::descriptor()->file()->FindServiceByName(
        "BalanceService");
    auto* factory = google::protobuf::MessageFactory::generated_factory();
    for (int i = 0; i < service->method_count(); ++i) {
      out.push_back(factory->GetPrototype(service->method(i)->input_type()));
    }
    return out;
  }();
  return prototypes;
}

/// The prototype chosen by `selector`.
inline std::unique_ptr<google::protobuf::Message> NewRequest(unsigned char selector) {
  const auto& all = RequestPrototypes();
  return std::unique_ptr<google::protobuf::Message>(all[selector % all.size()]->New());
}

/// Same field values, with NaN equal to NaN whatever its payload and sign
/// (JSON has one "NaN") and -0 equal to 0 (as double comparison has it).
inline bool SameValues(const google::protobuf::Message& a, const google::protobuf::Message& b) {
  google::protobuf::util::DefaultFieldComparator comparator;
  comparator.set_treat_nan_as_equal(true);
  google::protobuf::util::MessageDifferencer differencer;
  differencer.set_field_comparator(&comparator);
  differencer.set_message_field_comparison(
      google::protobuf::util::MessageDifferencer::EQUIVALENT);  // unset = default
  return differencer.Compare(a, b);
}

}  // namespace balance::fuzz
