/*!
  \file SequenceReplay.h
  \brief A recorded sequence through the observer and the controller, offline, in open loop.
*/
#pragma once

#include <deque>
#include <memory>
#include <string>
#include <vector>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpImage.h>

#include <visp_active/core/ActiveServo.h>
#include <visp_active/recording/Sequence.h>
#include <visp_active/vision/TagTracker.h>

namespace visp_active
{
/*!
  \struct ReplayLog
  \brief What ActiveServo did over a replayed sequence, one sample per control period (twists.csv
  row), row-major.
*/
struct ReplayLog {
  unsigned int pointCount = 0;      //!< N, the number of points
  std::vector<double> t;            //!< the servo's clock (s): the period's stamp less the first period's
  std::vector<double> period;       //!< the time elapsed since the previous period (s), as given to the servo
  std::vector<int> frame;           //!< 1 at the periods where a frame reached the servo
  std::vector<int> phase;           //!< Phase as int: 0 norm, 1 align, 2 classical
  std::vector<int> active;          //!< 1 while the active term is on
  std::vector<double> indicator;    //!< ActiveServo::activationIndicator()
  std::vector<double> sigmaSquared; //!< ActiveServo::sigmaSquared(), the mean excitation
  std::vector<double> nu;           //!< ActiveServo::nu() (NaN before the first measurement)
  std::vector<double> chiHat;       //!< the inverse depths the law used (1/m), N per sample
  std::vector<double> chi;          //!< true inverse depths from poses.csv (1/m), N per sample; NaN without a pose
  std::vector<double> features;     //!< the features the law used (normalized), 2N per sample; NaN before the first
  std::vector<double> command;      //!< the command the servo would have sent, u_{k+1} (6 per sample)
  std::vector<double> twist;        //!< the executed twist given to the servo, twists.csv (6 per sample)
  unsigned int framesDelivered = 0; //!< frames that reached the servo
  unsigned int framesMissed = 0;    //!< image frames in which the tag was not found
  unsigned int framesSkipped = 0;   //!< frames exposed after the servo declared the target lost (not searched)
  unsigned int framesPending = 0;   //!< frames exposed, not yet delivered when the sequence ended (or after its end)
  std::string status;               //!< servoStatusName() at the last period
  std::string message;              //!< ActiveServo::message() at the last period

  /*! Number of samples. */
  size_t size() const { return t.size(); }
};

/*!
  \class SequenceReplay
  \brief Runs a Sequence through ActiveServo as its loop would have, without a robot: at each
  control period (a row of twists.csv), the frames exposed by then are measured (corners as given,
  or the image read and searched by TagTracker, in the window the servo predicted first, as
  ImageSensor does), the oldest frame whose arrival has passed is delivered with its exposure
  stamp (one per period, as CaseSimulation delivers late frames), and the servo is updated with the
  recorded twist and period. The servo's commands are logged, not executed: the twists are the
  recording's (open loop).

  So a sequence recorded from CaseSimulation replays, with the settings it carries
  (Sequence::servo) and the robot's limits of each period (Sequence::limits, given to the servo
  again), to the same estimates and commands as its closed loop, to the rounding of the pixel
  coordinates (frames.csv). A recording without limits replays as a robot without them: the
  estimates, the phases and the activation are the same, the commands differ where an arm's
  limits bounded them. The settings'
  dt is the sequence's control.dt. Frames exposed after the servo declared the target lost are not
  searched, as CaseSimulation takes none then.

  DepthSource::External and ActivationCriterion::Mode::Oracle take the true depths from the pose
  of poses.csv at or before each period; DepthSource::Constant takes desired.depths.
*/
class SequenceReplay
{
public:
  /*!
    \param sequence the recording (Sequence::validate), \param settings the controller's (its dt
    replaced by the sequence's), \param law the control law and \param depth the depth source, as
    ActiveServo's, \param detector the detector's settings and \param searchWindow whether to search
    the predicted window first, for image frames (TagTracker). Throws std::invalid_argument
    for a sequence or settings that cannot be replayed: a depth source or activation that needs
    what the sequence lacks (desired.depths, poses.csv), image frames of a target that is not the
    tag's square.
  */
  SequenceReplay(const Sequence &sequence, const ServoSettings &settings, ControlLaw law = ControlLaw::Active,
                 DepthSource depth = DepthSource::Observer, const DetectorSettings &detector = DetectorSettings(),
                 bool searchWindow = true);
  /*! With the settings the servo ran with, Sequence::servo (the defaults of data/paper.toml for a
      recording that does not carry them): the replay of what ran. */
  explicit SequenceReplay(const Sequence &sequence, ControlLaw law = ControlLaw::Active,
                          DepthSource depth = DepthSource::Observer, const DetectorSettings &detector = DetectorSettings(),
                          bool searchWindow = true);

  /*! Replays one control period; false once every period is done. Throws std::invalid_argument
      naming the row of frames.csv whose image cannot be read or that the servo refuses (a frame
      later than tracking.max_latency). */
  bool step();
  /*! Replays to the end and returns the log. One thread at a time (ExclusiveUse). */
  const ReplayLog &run();
  /*! Up to \p n periods, under the same rule; returns how many ran. */
  unsigned int runSteps(unsigned int n);

  /*! The log so far. */
  const ReplayLog &log() const { return m_log; }
  /*! The sequence it replays. */
  const Sequence &sequence() const { return m_sequence; }
  /*! The controller. */
  const ActiveServo &servo() const { return m_servo; }
  /*! The detection of image frames (nullptr for corner frames). */
  const TagTracker *tracker() const { return m_tracker.get(); }
  /*! The next period to replay (twists.csv row index from 0). */
  unsigned int periodIndex() const { return m_k; }

private:
  void expose(unsigned int frame);
  void trueDepths(double stamp);
  void record(bool fresh);

  Sequence m_sequence;
  bool m_needsTruth;
  ActiveServo m_servo;
  std::unique_ptr<TagTracker> m_tracker;
  vpImage<unsigned char> m_image;
  vpColVector m_s, m_chi, m_u;
  std::deque<std::pair<unsigned int, vpColVector>> m_pending; // frames on their way: (row, features)
  unsigned int m_k = 0, m_nextFrame = 0, m_nextPose = 0;
  ReplayLog m_log;
};
} // namespace visp_active
