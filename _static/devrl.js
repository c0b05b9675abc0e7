// Tables a reader can sort (click a column's heading; again to reverse) and, where
// they list claims (a "verdict" column), filter by any text of their rows; figures
// never shrunk below a legible size.
(() => {
  // A figure is never shown so small that its smallest text (its height in the
  // bitmap rides on the image as a class, devrl-smallest-<tenths of a pixel>) is
  // under LEGIBLE_PX on the screen; a figure wider than its column then scrolls
  // inside its own box, under a cue saying so.
  const LEGIBLE_PX = 10;
  const minScale = (img) => {
    const match = img.className.match(/devrl-smallest-(\d+)/);
    return match ? LEGIBLE_PX / (parseInt(match[1], 10) / 10) : 0;
  };

  const legible = (img) => {
    const box = document.createElement("div");
    box.className = "devrl-figure-box";
    img.replaceWith(box);
    box.appendChild(img);
    const cue = document.createElement("div");
    cue.className = "devrl-scroll-cue";
    cue.textContent = "↔ wider than the screen: scroll the figure sideways";
    box.after(cue);
    const fit = () => {
      const width = Math.max(box.clientWidth, Math.ceil(img.naturalWidth * minScale(img)));
      img.style.width = `${Math.min(width, img.naturalWidth)}px`;
      cue.hidden = box.scrollWidth <= box.clientWidth + 1;
    };
    if (img.complete) fit(); else img.addEventListener("load", fit);
    window.addEventListener("resize", fit);
  };

  const number = (text) => {
    const match = text.replace(/[,\u202f]/g, "").replace("−", "-").match(/^\s*(-?\d+(\.\d+)?)/);
    return match ? parseFloat(match[1]) : null;
  };

  // An animation (a GIF) gets a pause/play button: pausing freezes the frame shown
  // (drawn on a canvas over it); a reader who prefers reduced motion starts paused.
  const controls = (img) => {
    const box = document.createElement("div");
    box.className = "devrl-animation-box";
    img.replaceWith(box);
    box.appendChild(img);
    const canvas = document.createElement("canvas");
    const button = document.createElement("button");
    button.type = "button";
    button.className = "devrl-play";
    box.append(canvas, button);
    let paused = window.matchMedia("(prefers-reduced-motion: reduce)").matches;
    const show = () => {
      if (paused) {
        canvas.width = img.naturalWidth;
        canvas.height = img.naturalHeight;
        canvas.getContext("2d").drawImage(img, 0, 0);
      }
      canvas.hidden = !paused;
      img.style.visibility = paused ? "hidden" : "visible";
      button.textContent = paused ? "▶ play" : "❚❚ pause";
      button.setAttribute("aria-pressed", String(paused));
      button.setAttribute("aria-label", paused ? "play the animation" : "pause the animation");
    };
    button.addEventListener("click", () => { paused = !paused; show(); });
    if (img.complete) show(); else img.addEventListener("load", show);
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

  // A table of claims gets a filter box from this many rows on.
  const FILTERED_ROWS = 10;

  // A table of claims (or of deviations) becomes one card per row on a narrow screen
  // (_static/devrl.css): each cell is labelled with its column's heading.
  const cards = (table, headings) => {
    table.classList.add("devrl-cards");
    Array.from(table.tBodies[0].rows).forEach((row) => Array.from(row.cells).forEach((cell, i) => {
      if (!cell.dataset.label && headings[i]) cell.dataset.label = headings[i].textContent.trim();
    }));
  };

  // Every page links the whole book as one PDF, shipped beside the built pages
  // (``python -m devrl.book.pdf --ship``, which ``make book`` runs).
  const pdfLink = () => {
    const buttons = document.querySelector(".article-header-buttons");
    if (!buttons) return;
    const link = document.createElement("a");
    link.className = "btn btn-sm devrl-pdf-link";
    link.href = `${document.documentElement.dataset.content_root || ""}devrl.pdf`;
    link.textContent = "PDF";
    link.title = "The whole book as one PDF";
    buttons.prepend(link);
  };

  // The first use of each glossary term in a page's prose links to its entry. The terms
  // are read from the glossary page itself; a single letter is left alone (it would catch
  // words), and so are the verdict words, which their badges already link.
  const SKIPPED = "a, code, pre, script, style, summary, h1, h2, h3, h4, mjx-container, "
    + ".cell_input, .verdict, thead, .headerlink";
  const linkTerms = async () => {
    const root = document.documentElement.dataset.content_root || "";
    const glossary = `${root}book/glossary.html`;
    if (location.pathname.endsWith("/book/glossary.html")) return;
    let page;
    try {
      page = new DOMParser().parseFromString(await (await fetch(glossary)).text(), "text/html");
    } catch (error) {
      return;  // a page opened from a file: no glossary to read, no links
    }
    const badges = new Set(Array.from(document.querySelectorAll("span.verdict"))
      .map((s) => s.textContent.trim()));
    const terms = Array.from(page.querySelectorAll("dt[id]"))
      .map((dt) => [dt.textContent.replace(/¶|#/g, "").trim(), dt.id])
      .filter(([term]) => term.length > 1 && !badges.has(term))
      .sort((a, b) => b[0].length - a[0].length);
    const article = document.querySelector(".bd-article");
    if (!article) return;
    const escape = (text) => text.replace(/[.*+?^${}()|[\]\\]/g, "\\$&");
    for (const [term, id] of terms) {
      const pattern = new RegExp(`(^|[^\\w-])(${escape(term)})(?![\\w-])`);
      const walker = document.createTreeWalker(article, NodeFilter.SHOW_TEXT, {
        acceptNode: (node) => (node.parentElement.closest(SKIPPED)
          ? NodeFilter.FILTER_REJECT : NodeFilter.FILTER_ACCEPT),
      });
      for (let node = walker.nextNode(); node; node = walker.nextNode()) {
        const match = pattern.exec(node.textContent);
        if (!match) continue;
        const start = match.index + match[1].length;
        const word = node.splitText(start);
        word.splitText(term.length);
        const link = document.createElement("a");
        link.className = "devrl-term devrl-first-use";
        link.href = `${glossary}#${id}`;
        word.replaceWith(link);
        link.appendChild(word);
        break;
      }
    }
  };


  // The right-hand contents lists each section's claims under its heading, so a
  // reader can go straight to a claim; the claim's own anchor and words are used.
  const claimsInContents = () => {
    const nav = document.querySelector("#pst-page-toc-nav");
    if (!nav) return;
    const sections = [];
    nav.querySelectorAll("li.toc-h2 > a.nav-link").forEach((entry) => {
      const section = document.getElementById(decodeURIComponent(entry.hash.slice(1)));
      if (!section) return;
      const anchors = section.querySelectorAll("a[id^='claim-']");
      if (!anchors.length) return;
      let list = entry.parentElement.querySelector(":scope > ul");
      if (!list) {
        list = document.createElement("ul");
        list.className = "nav section-nav flex-column";
        entry.parentElement.appendChild(list);
      }
      anchors.forEach((anchor) => {
        const words = [];
        for (let node = anchor.nextSibling; node && node.nodeName !== "DETAILS";
          node = node.nextSibling) words.push(node.textContent);
        const item = document.createElement("li");
        item.className = "toc-h3 nav-item toc-entry devrl-toc-claim";
        const link = document.createElement("a");
        link.className = "reference internal nav-link";
        link.href = `#${anchor.id}`;
        link.textContent = `${anchor.textContent} ${words.join("").trim()} `;
        const row = anchor.closest("tr");
        const verdict = row && row.querySelector(".verdict");
        if (verdict) link.appendChild(verdict.cloneNode(true)).classList.add("devrl-toc-verdict");
        item.appendChild(link);
        list.appendChild(item);
      });
      entry.parentElement.classList.add("devrl-toc-has-claims");
      sections.push([section, entry.parentElement]);
    });
    // Only the claims of the section being read are listed open, as the theme
    // opens a heading's subsections, so the contents stays short.
    const open = () => {
      let current = null;
      sections.forEach(([section, item]) => {
        if (section.getBoundingClientRect().top <= 120) current = item;
      });
      sections.forEach(([, item]) => item.classList.toggle("devrl-toc-open", item === current));
    };
    window.addEventListener("scroll", open, { passive: true });
    open();
  };

  document.addEventListener("DOMContentLoaded", () => {
    pdfLink();
    claimsInContents();
    linkTerms();
    document.querySelectorAll("article img.devrl-figure").forEach(legible);
    document.querySelectorAll("article img.devrl-animation").forEach(controls);
    document.querySelectorAll("article table").forEach((table) => {
      if (!table.tHead || !table.tHead.rows.length || !table.tBodies.length
          || table.tBodies[0].rows.length < 2) return;
      const headings = Array.from(table.tHead.rows[table.tHead.rows.length - 1].cells);
      headings.forEach((heading, column) => {
        heading.classList.add("devrl-sortable");
        heading.title = "Sort by this column";
        heading.addEventListener("click", () => sortBy(table, column, heading));
      });
      const named = (name) => headings.some((h) => h.textContent.trim() === name);
      if (named("verdict") && table.tBodies[0].rows.length >= FILTERED_ROWS) addFilter(table);
      if (named("verdict") || named("why")) cards(table, headings);
    });
  });
})();
