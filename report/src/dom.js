// Small helpers to build the page without a framework.

export function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attrs)) {
    if (value === undefined || value === null || value === false) continue;
    if (key === 'class') node.className = value;
    else if (key === 'text') node.textContent = value;
    else if (key.startsWith('on')) node.addEventListener(key.slice(2), value);
    else node.setAttribute(key, value === true ? '' : String(value));
  }
  for (const child of children.flat()) {
    if (child === null || child === undefined || child === false) continue;
    node.append(child instanceof Node ? child : document.createTextNode(String(child)));
  }
  return node;
}

export function section(title, id, ...children) {
  return el('section', { class: 'tr-section', id }, el('h2', { text: title }), ...children);
}

/** A two-column table of name -> value; each value cell carries data-name. */
export function keyValueTable(entries, { className = '', format = String, unit = null } = {}) {
  const body = el('tbody');
  for (const [name, value] of entries) {
    body.append(el('tr', {},
      el('th', { scope: 'row', text: name }),
      el('td', { class: 'num', 'data-name': name, text: format(value) }),
      unit ? el('td', { class: 'unit', text: unit(name) }) : null));
  }
  return el('table', { class: `tr-table ${className}` }, body);
}
