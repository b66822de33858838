#pragma once
// Training the classifier and the pose networks on the primitives dataset (primitive_samples.hpp), as
// `pose6d train --task classify|translation|rotation|sign` runs it: Adam on the task's loss (the
// classifier: the NLL of the log-softmax output, eq. 3.6; translation and rotation: L1 or L2,
// eqs. 3.9-3.10; sign: the binary cross-entropy, eq. 3.12), plus the weighted orthogonality
// regulariser of a feature transform (eq. 3.4) where the network has one, a step decay of the learning rate,
// one checkpoint per epoch into the model folder (model_folder.hpp) and a CSV log, `resume` to go on
// from the last checkpoint.
//
// Deterministic on one thread: the data come from the seeds, and each epoch reseeds torch's
// generator from (seed, epoch) for its shuffle, jitter and dropout, so a resumed run repeats the
// epochs an uninterrupted one would have run.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "pose6d/learn/classifier.hpp"
#include "pose6d/learn/pose_regressor.hpp"
#include "pose6d/learn/primitive_samples.hpp"

namespace pose6d::learn {

// The loss of the translation and rotation networks ([PointNetGrasp] eqs. 3.9, 3.10, Tables 4.4-4.6):
// the mean absolute or the mean squared difference.
enum class RegressionLoss { l1, l2 };

struct TrainParams {
  // The classifier's shape; a pose network takes its points, global_features, point_features and classes (the
  // width of the one-hot class vector). classifier.points replaces data.points.
  ClassifierConfig classifier;
  // Translation and the euler head: on the targets; the 6D head: l2 the squared rotation distance,
  // l1 its square root (rotation_6d.hpp).
  RegressionLoss loss = RegressionLoss::l1;
  // The rotation network's head (pose_regressor.hpp): six_d trains on the symmetric rotation
  // distance (rotation_6d), euler on `loss` over (phi, theta, |psi|) as [PointNetGrasp].
  RotationHead rotation_head = RotationHead::euler;  // the one that measured better (docs/learn.md)
  SampleSourceParams data;      // data.seed and data.threads are replaced by seed and threads
  int train_frames = 1400;      // frames of the train split (about one sample each), >= 1
  int validation_frames = 350;  // >= 1
  int test_frames = 0;          // > 0: the test split is scored once after training, >= 0
  int epochs = 20;              // the total, counting epochs of a resumed run, >= 1
  int batch = 32;               // samples per step, >= 2 (batch norm needs two)
  double learning_rate = 1e-3;  // Adam's step size at epoch 1 ([PointNet]: 0.001), > 0
  double lr_decay = 0.7;        // the rate is multiplied by this every lr_decay_epochs ([PointNet]'s script), in (0, 1]
  int lr_decay_epochs = 20;     // >= 1
  double orthogonality_weight = 0.001;  // weight of eq. 3.4 in the loss ([PointNet]: 0.001), >= 0
  double jitter = 0.01;         // std. dev. of Gaussian noise added to the training points (unit-sphere units), >= 0
  std::uint64_t seed = 0;       // the data splits, the initial weights, each epoch's shuffle
  int threads = 1;              // torch's intra-op threads and the data generation's, >= 1
  std::string out_dir;          // the model folder (non-empty)
  bool resume = false;          // go on from out_dir's last checkpoint (the same parameters but epochs)
  // Every epoch trains on a train split of its own (train_frames frames of new models and poses,
  // seeded by (seed, epoch)), made by a background thread while the epoch before trains; false: one
  // train split for every epoch. The validation and test splits stay the same.
  bool fresh_data = false;

  // Throws InvalidArgument naming the field for a value outside the ranges above, and what the
  // nested structs reject.
  void validate() const;
};

struct EpochReport {
  int epoch = 0;  // from 1
  double learning_rate = 0;
  double train_loss = 0, train_accuracy = 0;            // mean over the epoch's steps; accuracy in [0, 1]
  double validation_loss = 0, validation_accuracy = 0;  // the task's loss alone, without the regulariser;
                                                        // accuracy: classify, sign (where defined); else NaN
  double validation_error = 0;  // translation: mean error, cm; rotation: mean error modulo the
                                // symmetries, degrees (psi's sign from the truth); else NaN
  double seconds = 0;  // the epoch's training and validation
};

struct TrainProgress {
  int epoch = 0, epochs = 0;
  int step = 0, steps = 0;  // within the epoch
  double loss = 0;          // mean so far in the epoch
};

struct TrainSummary {
  std::vector<EpochReport> epochs;  // the epochs this call ran (none when resumed at the end)
  int first_epoch = 1;              // > 1 when resumed
  int train_samples = 0, validation_samples = 0, test_samples = 0;
  int skipped_frames = 0;           // over all splits (too few points after the preprocessing)
  double data_seconds = 0;
  double test_accuracy = -1;                 // -1 without a test split (classify, sign)
  double test_error = -1;                    // -1 without a test split (translation: cm, rotation: degrees)
  std::vector<double> test_class_error;      // per class, in label order (NaN for a class without samples)
  std::vector<double> test_class_accuracy;   // per class, in label order (NaN for a class without samples)
  std::vector<std::vector<int>> test_confusion;  // [true class][predicted class] sample counts
};

// Trains and writes params.out_dir. Throws InvalidArgument for bad parameters, for a fresh run into
// a folder that holds a model already, or for a resumed run whose parameters differ from the
// folder's (naming the parameter); IoError / FormatError for a folder that cannot be written or read.
TrainSummary train_classifier(const TrainParams& params, const std::function<void(const TrainProgress&)>& on_step = {},
                              const std::function<void(const EpochReport&)>& on_epoch = {});

// The same for a pose network (params.out_dir gets model.json with its task and <task>.pt); the test
// split, if any, gives test_error (translation, rotation) or test_accuracy (sign), and per class.
TrainSummary train_pose_network(PoseTask task, const TrainParams& params,
                                const std::function<void(const TrainProgress&)>& on_step = {},
                                const std::function<void(const EpochReport&)>& on_epoch = {});

// Accuracy of a classifier on samples (fraction in [0, 1]; per class in `per_class` when given, the
// confusion matrix, [true label][predicted label] counts, in `confusion` when given).
double classification_accuracy(const PointNetClassifier& classifier, const std::vector<PrimitiveSample>& samples,
                               std::vector<double>* per_class = nullptr,
                               std::vector<std::vector<int>>* confusion = nullptr);

}  // namespace pose6d::learn
