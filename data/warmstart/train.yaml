# Training of the warm-start network (`landkit train-warmstart --config`; the keys are
# documented in toolkit/learn/train_config.h). MLP 9 -> 128 -> 128 -> n_out on z-score
# normalized inputs and outputs, Adam, early stopping on the validation loss.
hidden: [128, 128]
activation: tanh
epochs: 2000
learning_rate: 1.0e-3
batch_size: 64
weight_decay: 0.0
patience: 100
train_fraction: 0.8        # of the condition ids; validation 0.1, test the rest
validation_fraction: 0.1
seed: 1                    # overridden by --seed when given
num_threads: 1
