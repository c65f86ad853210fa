// ConfigureTrainingProcess: process-wide settings for a process that trains
// an offline learner. Torch frees and allocates the same large buffers every
// step (a CQL step handles 20 sampled actions per state). glibc returns such
// buffers to the kernel (mmap above 128 KiB, heap trimming), so every step
// page-faults them back in, which is costly on these VMs. Keeping freed memory
// in the process made a CQL step 1.65x faster (d2tsc train, 7.0 -> 11.6
// steps/s). It changes no result. Call once, before training.
#ifndef D2TSC_RL_TRAINING_PROCESS_H_
#define D2TSC_RL_TRAINING_PROCESS_H_

namespace d2tsc {

void ConfigureTrainingProcess();

}  // namespace d2tsc

#endif  // D2TSC_RL_TRAINING_PROCESS_H_
