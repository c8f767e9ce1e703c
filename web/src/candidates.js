// The list of the top candidates: rank, id, score (with its deviation or what asking would
// tell, for the learners that have them), "Prefer this", A/B, each row focusable. Used by main.js.
import { RANK_COLOURS, RANK_PATTERNS } from './view.js';

const $ = (id) => document.getElementById(id);
const TOP = 3;

/// Draws state.ranking's top rows into #candidates; `selected` is marked; `on.prefer(id)`,
/// `on.show(id)` and `on.alternate(top, id)` answer the row's controls.
export function renderCandidateList(state, selected, on) {
  const list = $('candidates');
  list.innerHTML = '';
  state.ranking.slice(0, TOP).forEach((entry, i) => {
    const li = document.createElement('li');
    li.dataset.id = entry.id;
    li.dataset.rank = entry.rank;
    if (entry.id === selected) li.classList.add('selected');
    const swatch = document.createElement('span');
    swatch.className = 'swatch';
    swatch.style.border = `3px ${RANK_PATTERNS[i]} ${RANK_COLOURS[i]}`;
    const what = document.createElement('span');
    what.className = 'what';
    what.innerHTML = `<strong>#${entry.rank}</strong> ${entry.id}${entry.corrected ? ' (corrected)' : ''}<br>`;
    const score = document.createElement('span');
    score.className = 'score';
    // A Bayesian learner's score comes with its standard deviation; a learner that chooses its
    // questions says how much the comparison with the top would tell it.
    // Before any feedback (a fresh model scores every candidate 0) the order is the seeded
    // tie-break: say so instead of printing "score 0.000" on every row.
    const untaught = state.session.model_version === 0 && !state.session.started_from_model && entry.score === 0
      && entry.score_sd === undefined;
    score.textContent = (untaught ? 'not scored yet' : `score ${entry.score.toFixed(3)}`)
      + (entry.score_sd !== undefined ? ` ± ${entry.score_sd.toFixed(3)}` : '')
      + (entry.information_bits !== undefined ? ` · asks ${entry.information_bits.toFixed(2)} bits` : '');
    if (untaught)
      score.title = 'The robot has learned nothing yet: until your first feedback every candidate scores 0 and the order is a fixed tie-break';
    if (entry.information_bits !== undefined)
      score.title = 'Shown here because comparing it with the top would tell the robot this much about your preference';
    what.appendChild(score);
    const button = document.createElement('button');
    button.className = 'prefer';
    if (i === 0) {
      button.textContent = 'top';
      button.disabled = true;
      button.classList.remove('prefer');
    } else {
      button.textContent = 'Prefer this';
      button.addEventListener('click', (event) => {
        event.stopPropagation();
        on.prefer(entry.id);
      });
    }
    li.append(swatch, what);
    if (i > 0) {
      // A/B: the arm plays the top and this one in turn, to compare them.
      const ab = document.createElement('button');
      ab.className = 'ab';
      ab.textContent = 'A/B';
      ab.title = `Play the top (${state.ranking[0].id}) and ${entry.id} in turn`;
      ab.setAttribute('aria-label', `Play the top, ${state.ranking[0].id}, and ${entry.id} in turn`);
      ab.addEventListener('click', (event) => {
        event.stopPropagation();
        on.alternate(state.ranking[0].id, entry.id);
      });
      li.appendChild(ab);
    }
    li.appendChild(button);
    // A row is a control of its own: focusable, and Enter or Space shows the candidate.
    li.tabIndex = 0;
    li.setAttribute('aria-label', `Candidate ${entry.id}, rank ${entry.rank}: show it`);
    li.addEventListener('click', () => on.show(entry.id));
    li.addEventListener('keydown', (event) => {
      if (event.target !== li || (event.key !== 'Enter' && event.key !== ' ')) return;
      event.preventDefault();
      on.show(entry.id);
    });
    list.appendChild(li);
  });
  const total = document.createElement('li');
  total.className = 'hint';
  total.style.cursor = 'default';
  total.textContent = `${state.taskDoc.candidates} candidates in all`;
  list.appendChild(total);
}
