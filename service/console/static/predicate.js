// The rule language's evaluator, as physmem_client.predicates has it: a condition on a missing
// key is false, a boolean is never a number, a dotted key reads a nested object. Checked against
// tests/data/predicates.json like the Python one.

const isNumber = (v) => typeof v === "number";
const isObject = (v) => v !== null && typeof v === "object" && !Array.isArray(v);

function lookup(state, key) {
  if (Object.hasOwn(state, key)) return [true, state[key]];
  if (!key.includes(".")) return [false, null];
  let current = state;
  for (const part of key.split(".")) {
    if (!isObject(current) || !Object.hasOwn(current, part)) return [false, null];
    current = current[part];
  }
  return [true, current];
}

function same(left, right) {
  if (typeof left === "boolean" || typeof right === "boolean") return left === right;
  if (left === null || right === null || typeof left !== "object" || typeof right !== "object") {
    return left === right;
  }
  return JSON.stringify(left) === JSON.stringify(right);
}

const member = (item, options) => options.some((option) => same(item, option));

function sized(value) {
  if (typeof value === "string" || Array.isArray(value)) return value.length;
  if (isObject(value)) return Object.keys(value).length;
  return null;
}

function condition(op, key, value, state) {
  const [present, found] = lookup(state, key);
  if (op === "exists") return present;
  if (!present) return false;
  switch (op) {
    case "eq": return same(found, value);
    case "ne": return !same(found, value);
    case "in": return member(found, value);
    case "not_in": return !member(found, value);
    case "lt": return isNumber(found) && found < value;
    case "le": return isNumber(found) && found <= value;
    case "gt": return isNumber(found) && found > value;
    case "ge": return isNumber(found) && found >= value;
    case "contains":
      if (typeof found === "string") return typeof value === "string" && found.includes(value);
      return Array.isArray(found) && member(value, found);
    case "empty": return sized(found) === 0;
    case "nonempty": { const size = sized(found); return size !== null && size > 0; }
    default: return false;
  }
}

export function holds(predicate, state) {
  if (!predicate || Object.keys(predicate).length === 0) return true;
  if (Array.isArray(predicate.all)) return predicate.all.every((p) => holds(p, state));
  if (Array.isArray(predicate.any)) return predicate.any.some((p) => holds(p, state));
  if (predicate.not !== undefined) return !holds(predicate.not, state);
  return condition(predicate.op, predicate.key, predicate.value, state);
}

// The DESIGN's "matches": the action is one the rule speaks about, and its condition holds.
export function matches(rule, experience) {
  const actions = rule.actions || [];
  if (actions.length && !actions.includes(experience.action.type)) return false;
  return holds(rule.when, experience.symbolic_state || {});
}
