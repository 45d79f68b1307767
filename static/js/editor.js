/* The source editor: CodeMirror 6 in place of each textarea.source-editor on the page, with line
   numbers, RDF/XML or Turtle highlighting (from the page's format select, else from the text) and
   "Show line N in the editor" on parse errors moving the cursor to that line.

   An ES module: the bare specifiers resolve through the page's import map ({% vendor_importmap %},
   packages vendored by tools/vendor_js.py). Progressive enhancement: the textarea stays in the form,
   hidden, and gets the editor's text back when the form is submitted; without JavaScript, or if the
   modules fail to load, the plain textarea (and static/js/kb.js's caret jump) works as before. */
import {EditorState, Compartment} from "@codemirror/state";
import {
  EditorView, keymap, lineNumbers, highlightActiveLine, highlightActiveLineGutter, highlightSpecialChars,
  drawSelection,
} from "@codemirror/view";
import {
  StreamLanguage, syntaxHighlighting, defaultHighlightStyle, bracketMatching, indentUnit,
} from "@codemirror/language";
import {defaultKeymap, history, historyKeymap, indentWithTab} from "@codemirror/commands";
import {classHighlighter} from "@lezer/highlight";
import {xml} from "@codemirror/lang-xml";
import {turtle} from "@codemirror/legacy-modes/mode/turtle";

const turtleLanguage = StreamLanguage.define(turtle);

// RDF/XML starts with a declaration, a comment, a doctype or an element (<rdf:RDF ...>); Turtle may start
// with an IRI (<http://...> a owl:Class), which is none of these.
const XML_START = /^\s*<(\?xml|!--|!DOCTYPE|[A-Za-z_][\w.-]*(:[A-Za-z_][\w.-]*)?[\s/>])/;

// The language for a format name (planner/owl/formats.py); "" means: guess from the text.
function languageFor(format, text) {
  if (!format) format = XML_START.test(text) ? "xml" : /^\s*[[{]/.test(text) ? "json-ld" : "turtle";
  if (format === "xml") return xml();
  if (format === "turtle" || format === "nt") return turtleLanguage;
  return [];  // JSON-LD: line numbers, no highlighting
}

// The CSP nonce of this response (on the import map); CodeMirror's <style> element needs it.
function cspNonce() {
  const map = document.querySelector('script[type="importmap"]');
  return (map && map.nonce) || "";
}

const theme = EditorView.theme({
  "&": {border: "1px solid #b9c3cf", borderRadius: "4px", backgroundColor: "#fff", fontSize: "0.9em"},
  "&.cm-focused": {outline: "2px solid #3b76b5", outlineOffset: "1px"},
  ".cm-scroller": {fontFamily: "var(--mono, monospace)", lineHeight: "1.35", overflow: "auto"},
  ".cm-gutters": {backgroundColor: "#f3f5f8", color: "#4d5966", borderRight: "1px solid #dde3ea"},
});

function enhance(textarea) {
  const form = textarea.form;
  const formatSelect = form && form.querySelector('select[name="format"]');
  const language = new Compartment();
  const rows = parseInt(textarea.getAttribute("rows"), 10) || 18;
  const view = new EditorView({
    state: EditorState.create({
      doc: textarea.value,
      extensions: [
        lineNumbers(), highlightActiveLineGutter(), highlightActiveLine(), highlightSpecialChars(),
        drawSelection(), history(), bracketMatching(), indentUnit.of("  "),
        syntaxHighlighting(defaultHighlightStyle),
        syntaxHighlighting(classHighlighter),  // stable tok-* classes beside the colours
        language.of(languageFor(formatSelect ? formatSelect.value : "", textarea.value)),
        keymap.of([...defaultKeymap, ...historyKeymap, indentWithTab]),
        theme,
        EditorView.theme({".cm-scroller": {minHeight: `${Math.max(rows, 8) * 1.35}em`, maxHeight: "75vh"}}),
        EditorView.cspNonce.of(cspNonce()),
        EditorView.contentAttributes.of({"aria-label": labelFor(textarea), spellcheck: "false"}),
      ],
    }),
  });
  textarea.parentNode.insertBefore(view.dom, textarea.nextSibling);
  // the scrolling box is reachable by keyboard too (long lines scroll sideways without the caret)
  view.scrollDOM.tabIndex = 0;
  view.scrollDOM.setAttribute("aria-label", `${labelFor(textarea)} (scroll)`);
  textarea.hidden = true;
  textarea.required = false;  // it holds the editor's text only from submit on; the server checks it
  textarea.setAttribute("aria-hidden", "true");
  textarea.codeMirror = view;  // for other scripts on the page
  // the textarea's <label for=...> now focuses the editor
  document.querySelectorAll(`label[for="${CSS.escape(textarea.id)}"]`).forEach((label) => {
    label.addEventListener("click", (event) => { event.preventDefault(); view.focus(); });
  });
  if (formatSelect) {
    formatSelect.addEventListener("change", () => {
      view.dispatch({effects: language.reconfigure(languageFor(formatSelect.value, view.state.doc.toString()))});
    });
  }
  if (form) {
    form.addEventListener("submit", () => { textarea.value = view.state.doc.toString(); });
    form.addEventListener("formdata", (event) => { event.formData.set(textarea.name, view.state.doc.toString()); });
  }
  return view;
}

function labelFor(textarea) {
  const label = textarea.id && document.querySelector(`label[for="${CSS.escape(textarea.id)}"]`);
  return label ? label.textContent.trim() : "Source";
}

// Select line `number` (from `column`, 1-based) and scroll it to the middle of the editor.
export function gotoLine(view, number, column) {
  const doc = view.state.doc;
  const line = doc.line(Math.min(Math.max(number, 1), doc.lines));
  const from = line.from + Math.min(Math.max((column || 1) - 1, 0), line.length);
  view.dispatch({
    selection: {anchor: from, head: line.to},
    effects: EditorView.scrollIntoView(from, {y: "center"}),
  });
  view.focus();
}

const views = Array.from(document.querySelectorAll("textarea.source-editor")).map(enhance);
if (views.length) {
  const view = views[0];
  document.querySelectorAll("[data-goto-line]").forEach((button) => {
    button.addEventListener("click", (event) => {
      event.stopPropagation();  // the editor, not static/js/kb.js's textarea jump
      gotoLine(view, parseInt(button.getAttribute("data-goto-line"), 10),
               parseInt(button.getAttribute("data-goto-column"), 10));
    });
  });
  const error = document.getElementById("parse-error");
  if (error && error.getAttribute("data-line")) {
    gotoLine(view, parseInt(error.getAttribute("data-line"), 10),
             parseInt(error.getAttribute("data-column") || "1", 10));
  }
}
