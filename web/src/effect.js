// "What your feedback did": after a re-rank or a correction, where the chosen trajectory went,
// how the top three changed, and when the robot still proposes another, the model's margin
// and reasons (GET .../explain). Used by main.js.

const $ = (id) => document.getElementById(id);
const TOP = 3;

export function hideEffect() {
  $('effect').hidden = true;
}

const ids = (ranking) => ranking.slice(0, TOP).map((entry) => entry.id).join(', ');

/// Says what a feedback did to the ranking: where the preferred trajectory went, how the top
/// three changed, and, when the robot still proposes another one, by how much the model
/// prefers it and why (the explanation of the two by feature group).
export async function showEffect({ state, api }, before, after, preferred) {
  const rankOf = (ranking, id) => ranking.findIndex((entry) => entry.id === id) + 1;
  const was = rankOf(before, preferred);
  const now = rankOf(after, preferred);
  const top = after[0];
  const sentences = [];
  sentences.push(was > 0
    ? `You preferred ${preferred} (#${was}); it is now #${now} of ${after.length}.`
    : `Your corrected trajectory ${preferred} is #${now} of ${after.length}.`);
  const topBefore = ids(before), topAfter = ids(after);
  sentences.push(topBefore === topAfter ? `The top three are unchanged (${topAfter}).` : `Top three: ${topBefore} → ${topAfter}.`);
  const reasons = $('effect-reasons');
  reasons.innerHTML = '';
  if (top.id === preferred) {
    sentences.push(`The robot now proposes ${preferred}.`);
  } else {
    const entry = after.find((e) => e.id === preferred);
    const margin = top.score - (entry ? entry.score : 0);
    sentences.push(`The robot still proposes ${top.id}: the model scores it ${margin.toFixed(3)} above ${preferred}` +
      (top.id === before[0].id ? ', so the top did not change. More feedback of the same kind moves it further.'
        : ` (it proposed ${before[0].id} before).`));
    try {
      const why = await api.explain(state.sessionId, state.task, top.id, preferred);
      for (const sentence of why.sentences.slice(0, 3)) {
        // The reason in words; its strongest feature (named as in docs/features.md) on hover.
        const li = document.createElement('li');
        const cut = sentence.indexOf(' (mostly ');
        li.textContent = cut > 0 ? sentence.slice(0, cut) : sentence;
        li.title = sentence;
        reasons.appendChild(li);
      }
    } catch (error) {
      // The explanation is extra: the feedback itself was stored.
    }
  }
  $('effect-text').textContent = sentences.join(' ');
  $('effect').hidden = false;
  // The button pressed is gone with the old list: keyboard focus goes to what the feedback did.
  $('effect').focus();
}
