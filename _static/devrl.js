// Tables a reader can sort (click a column's heading; again to reverse) and, where
// they list claims (a "verdict" column), filter by any text of their rows.
(() => {
  const number = (text) => {
    const match = text.replace(/,/g, "").replace("−", "-").match(/^\s*(-?\d+(\.\d+)?)/);
    return match ? parseFloat(match[1]) : null;
  };

  const sortBy = (table, column, heading) => {
    const body = table.tBodies[0];
    const rows = Array.from(body.rows);
    const ascending = heading.dataset.sorted !== "ascending";
    const key = (row) => (row.cells[column] ? row.cells[column].textContent.trim() : "");
    const numeric = rows.every((row) => key(row) === "—" || number(key(row)) !== null);
    rows.sort((a, b) => {
      const [x, y] = [key(a), key(b)];
      const order = numeric ? (number(x) ?? -Infinity) - (number(y) ?? -Infinity)
                            : x.localeCompare(y, undefined, { numeric: true });
      return ascending ? order : -order;
    });
    rows.forEach((row) => body.appendChild(row));
    table.querySelectorAll("th[data-sorted]").forEach((th) => delete th.dataset.sorted);
    heading.dataset.sorted = ascending ? "ascending" : "descending";
  };

  const addFilter = (table) => {
    const input = document.createElement("input");
    input.type = "search";
    input.className = "devrl-filter";
    input.placeholder = "Filter the claims (figure, words, verdict…)";
    input.setAttribute("aria-label", "Filter the claims of the table below");
    input.addEventListener("input", () => {
      const words = input.value.toLowerCase().split(/\s+/).filter(Boolean);
      Array.from(table.tBodies[0].rows).forEach((row) => {
        const text = row.textContent.toLowerCase();
        row.hidden = !words.every((word) => text.includes(word));
      });
    });
    (table.closest(".pst-scrollable-table-container") || table).before(input);
  };

  document.addEventListener("DOMContentLoaded", () => {
    document.querySelectorAll("article table").forEach((table) => {
      if (!table.tHead || !table.tBodies.length || table.tBodies[0].rows.length < 2) return;
      const headings = Array.from(table.tHead.rows[table.tHead.rows.length - 1].cells);
      headings.forEach((heading, column) => {
        heading.classList.add("devrl-sortable");
        heading.title = "Sort by this column";
        heading.addEventListener("click", () => sortBy(table, column, heading));
      });
      if (headings.some((h) => h.textContent.trim() === "verdict")) addFilter(table);
    });
  });
})();
