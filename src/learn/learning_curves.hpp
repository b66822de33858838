#pragma once
// The learning curves of a training run as a PNG beside training_log.csv (two panels: the train and
// validation loss; the accuracy, or the validation error in cm or degrees), drawn with the evaluate
// stage's charts. Private to the learn stage.
#include <string>
#include <vector>

#include "pose6d/learn/training.hpp"

namespace pose6d::learn::detail {

// Every epoch so far, in order; `metric` names the second panel ("accuracy", "error (cm)" ...).
// Nothing for no epochs. Throws IoError when the file cannot be written.
void write_learning_curves(const std::string& path, const std::vector<EpochReport>& epochs, const std::string& metric);

}  // namespace pose6d::learn::detail
