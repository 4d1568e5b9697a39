import type { PostExperimentQuestionnaireSpec } from "../../api/types";
import { Survey } from "../survey/Survey";
import type { StimulusProps } from "../types";

/** `post-experiment-questionnaire`: a survey at the end of the study (same keys and response). */
export function PostExperimentQuestionnaire(props: StimulusProps<PostExperimentQuestionnaireSpec>) {
  return <Survey {...props} />;
}
